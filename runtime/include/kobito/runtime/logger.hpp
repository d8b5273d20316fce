// The installation's log: timestamped lines with a level, to the console (stderr) and to a
// rotating file (docs/installation.md, "The log"). A line is formatted into a fixed buffer and
// written with one write(2) (through the record files' seam, kobito/config/record_file.hpp):
// logging does not allocate. A full disk drops lines from the file, not from the console, and
// the file goes on when there is space again. Safe to call from several threads.
#pragma once

#include <fmt/format.h>

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string_view>

#include "kobito/config/error.hpp"
#include "kobito/config/installation_def.hpp"
#include "kobito/config/types.hpp"

namespace kobito::runtime {

class Logger {
 public:
  static constexpr size_t kMaxLine = 1024;  // longer lines are cut

  // Console only, lines at `level` and above.
  explicit Logger(LogLevel level = LogLevel::kInfo);
  // Console (unless !console) and the file def.file, created with its folder if missing. When the
  // file would grow past def.max_file_bytes it is renamed FILE.1 (FILE.1 to FILE.2, ...) and a new
  // one started; FILE.(keep_files + 1) is deleted. Fails naming the folder or file.
  static Result<Logger> Open(const LogDef& def, bool console = true);
  ~Logger();
  Logger(Logger&&) noexcept;
  Logger& operator=(Logger&&) noexcept;

  template <class... Args>
  void Log(LogLevel level, fmt::format_string<Args...> format, Args&&... args) {
    if (level < level_) return;
    std::array<char, kMaxLine> text;
    const auto r = fmt::format_to_n(text.data(), text.size(), format, std::forward<Args>(args)...);
    Write(level, std::string_view(text.data(), std::min(r.size, text.size())));
  }
  template <class... Args>
  void Debug(fmt::format_string<Args...> format, Args&&... args) {
    Log(LogLevel::kDebug, format, std::forward<Args>(args)...);
  }
  template <class... Args>
  void Info(fmt::format_string<Args...> format, Args&&... args) {
    Log(LogLevel::kInfo, format, std::forward<Args>(args)...);
  }
  template <class... Args>
  void Warn(fmt::format_string<Args...> format, Args&&... args) {
    Log(LogLevel::kWarn, format, std::forward<Args>(args)...);
  }
  template <class... Args>
  void Error(fmt::format_string<Args...> format, Args&&... args) {
    Log(LogLevel::kError, format, std::forward<Args>(args)...);
  }

  // The log file, or empty for a console-only logger.
  const std::filesystem::path& file() const;
  // Lines the file lacks because the disk was full (the console had them).
  std::int64_t lost_lines() const;

 private:
  struct Impl;
  Logger(LogLevel level, std::unique_ptr<Impl> impl);
  void Write(LogLevel level, std::string_view text);
  LogLevel level_;
  std::unique_ptr<Impl> impl_;
};

// Lets a repeated report through at most once per period: a numerical blow-up that recurs every
// tick is logged once a second, not sixty times (shared/DESIGN.md, "Errors").
class Throttle {
 public:
  explicit Throttle(double period_s = 1.0) : period_ns_(StampNs(period_s * 1e9)) {}
  // True if the last report let through was at least a period before `now_ns` (steady_clock).
  bool Ready(StampNs now_ns) {
    if (last_ns_ && now_ns - *last_ns_ < period_ns_) return false;
    last_ns_ = now_ns;
    return true;
  }

 private:
  StampNs period_ns_;
  std::optional<StampNs> last_ns_;
};

}  // namespace kobito::runtime
