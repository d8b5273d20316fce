#include "kobito/runtime/output_rule.hpp"

#include <fmt/format.h>

namespace kobito::runtime {

namespace {

// One output: its folder exists, it is no folder itself, and it is new unless `force`.
Result<void> CheckOutputFile(const OutputFile& out, bool force) {
  namespace fs = std::filesystem;
  const std::string where = fmt::format("{} {}", out.option, out.path.string());
  std::error_code ec;
  const fs::path folder = out.path.has_parent_path() ? out.path.parent_path() : ".";
  if (!fs::is_directory(folder, ec))
    return Fail(where, fmt::format("no folder {} to write into", folder.string()));
  if (fs::is_directory(out.path, ec)) return Fail(where, "is a folder; give a file name");
  if (!force && fs::exists(fs::symlink_status(out.path, ec)))
    return Fail(where, "already exists; use --force to replace it");
  return {};
}

}  // namespace

Result<void> CheckOutputFiles(std::span<const OutputFile> outputs, bool force) {
  namespace fs = std::filesystem;
  auto resolved = [](const fs::path& p) {  // symlinks and ".." resolved where they exist
    std::error_code ec;
    fs::path r = fs::weakly_canonical(p, ec);
    return ec ? p.lexically_normal() : r;
  };
  for (auto out = outputs.begin(); out != outputs.end(); ++out) {
    if (out->path.empty()) continue;
    if (auto ok = CheckOutputFile(*out, force); !ok) return ok;
    const fs::path file = resolved(out->path);
    for (auto earlier = outputs.begin(); earlier != out; ++earlier)
      if (!earlier->path.empty() && resolved(earlier->path) == file)
        return Fail(
            fmt::format("{} {}", out->option, out->path.string()),
            fmt::format("{} names the same file; give each output its own", earlier->option));
  }
  return {};
}

Result<void> CheckOutputFolder(std::string_view option, const std::filesystem::path& folder,
                               std::span<const std::string> names, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(folder, ec)) return {};  // created with nothing in it
  if (!fs::is_directory(folder, ec))
    return Fail(fmt::format("{} {}", option, folder.string()), "is a file; give a folder");
  for (const std::string& name : names) {  // in a subfolder yet to be created, nothing to refuse
    const fs::path file = folder / name;
    if (!fs::is_directory(file.parent_path(), ec)) continue;
    if (auto ok = CheckOutputFile({option, file}, force); !ok) return ok;
  }
  return {};
}

}  // namespace kobito::runtime
