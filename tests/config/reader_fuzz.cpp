// libFuzzer target for the TOML reader (built by the `fuzz` preset, scripts/fuzz): any bytes must
// give either a document or a located error, and reading any field of a document must not crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "kobito/config/reader.hpp"

namespace {

// Reads every field of `t` as each kind the loaders ask for; errors are expected, crashes not.
void ReadAll(kobito::TableReader t, int depth) {
  for (const std::string& key : t.Keys()) {
    t.Number(key);
    t.String(key);
    t.Vec3(key);
    t.Quat(key);
    t.StringList(key);
    t.Vec3List(key);
    if (depth < 4) {
      ReadAll(t.Table(key), depth + 1);
      for (kobito::TableReader e : t.TableArray(key)) ReadAll(e, depth + 1);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto doc = kobito::ParseToml({reinterpret_cast<const char*>(data), size}, "fuzz.toml");
  if (!doc) {
    if (doc.error().where.rfind("fuzz.toml:", 0) != 0) std::abort();  // errors name the file
    return 0;
  }
  ReadAll(doc->root(), 0);
  if (auto err = doc->Finish(); err && err->where.rfind("fuzz.toml", 0) != 0) std::abort();
  return 0;
}
