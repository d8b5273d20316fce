// Reading TOML data files with errors that name the file, line and field.
//
// A TableReader reads the fields of one table. The first problem (missing field, wrong type,
// value out of range, unknown field) is recorded with "file:line: field.path: what" and every
// later read returns a default, so a loader reads all its fields and checks Finish() once:
//
//   auto doc = LoadToml(path);                 // Result<TomlFile>
//   TableReader body = doc->root().Table("body");
//   double mass_kg = body.Number("mass_kg", Positive());
//   if (auto err = doc->Finish()) return std::unexpected(*err);
//
// Finish() also reports fields that no reader asked for, so a typo in a data file is an error,
// not a silently ignored value.
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/config/error.hpp"

namespace kobito {

// Closed or open bounds on a number; default is any finite value.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  bool max_open = false;
};
inline Range Positive() { return {.min = 0.0, .min_open = true}; }
inline Range NonNegative() { return {.min = 0.0}; }
inline Range Between(double lo, double hi) { return {.min = lo, .max = hi}; }

namespace detail {
struct ReaderState;
struct TableHandle;
}  // namespace detail

class TableReader {
 public:
  // Each accessor reads field `key` of this table; a missing or bad field records an error.
  double Number(std::string_view key, Range range = {});
  double NumberOr(std::string_view key, double fallback, Range range = {});
  int Integer(std::string_view key, Range range = {});
  bool Bool(std::string_view key);
  std::string String(std::string_view key);
  // A file name: a relative one is made relative to the folder of the file the field is written
  // in (with LoadTomlOver, the user's file or the defaults').
  std::filesystem::path Path(std::string_view key);
  // One of `choices`; anything else is an error that lists them.
  std::string Choice(std::string_view key, const std::vector<std::string>& choices);
  // Vectors and point lists: `range` holds for every component.
  glm::dvec2 Vec2(std::string_view key, Range range = {});
  glm::dvec3 Vec3(std::string_view key, Range range = {});
  // Written [w, x, y, z]; must have unit norm within 1e-6.
  glm::dquat Quat(std::string_view key);
  std::vector<double> NumberList(std::string_view key, Range range = {});
  std::vector<std::string> StringList(std::string_view key);
  std::vector<glm::dvec3> Vec3List(std::string_view key, Range range = {});
  TableReader Table(std::string_view key);
  // An array of tables ([[key]] in TOML); missing means empty.
  std::vector<TableReader> TableArray(std::string_view key);
  bool Has(std::string_view key) const;
  std::vector<std::string> Keys() const;  // fields of this table, in file order

  // Records an error at this table (or at field `key` of it) found by the caller's own checks.
  void Error(std::string_view key, std::string what);
  // "file:line: path" of this table or of its field `key`.
  std::string Where(std::string_view key = {}) const;
  bool ok() const;

 private:
  friend class TomlFile;
  TableReader(std::shared_ptr<detail::ReaderState> state, std::shared_ptr<detail::TableHandle> t);
  std::shared_ptr<detail::ReaderState> state_;
  std::shared_ptr<detail::TableHandle> table_;
};

class TomlFile {
 public:
  TableReader root();
  // The first error recorded by any reader of this file, then unknown fields; nullopt if clean.
  std::optional<kobito::Error> Finish();
  const std::filesystem::path& path() const;
  // The whole document as TOML (an overlay's effective one), the fields read by Path() written as
  // the paths they resolved to, so that the text means the same wherever it is saved.
  std::string Text() const;

 private:
  friend Result<TomlFile> LoadToml(const std::filesystem::path& path);
  friend Result<TomlFile> LoadTomlOver(const std::filesystem::path& defaults,
                                       const std::filesystem::path& path);
  friend Result<TomlFile> ParseToml(std::string_view text, const std::filesystem::path& name);
  explicit TomlFile(std::shared_ptr<detail::ReaderState> state);
  std::shared_ptr<detail::ReaderState> state_;
};

// Data files over this size are refused (every TOML file of an installation is a few KiB).
inline constexpr std::uintmax_t kMaxTomlBytes = std::uintmax_t{16} << 20;

// Parses a file (a regular file of at most kMaxTomlBytes: regular_file.hpp); a syntax error names
// file:line:column.
Result<TomlFile> LoadToml(const std::filesystem::path& path);
// A file that names only what differs from `defaults`: its fields replace the defaults' key by key,
// tables merged recursively, arrays (and arrays of tables) replaced whole. Errors name the file and
// line a field was written in, so a typo in `path` is reported there. `path` the same file as
// `defaults` is read alone.
Result<TomlFile> LoadTomlOver(const std::filesystem::path& defaults,
                              const std::filesystem::path& path);
// Parses text as if it came from file `name` (tests, embedded data).
Result<TomlFile> ParseToml(std::string_view text, const std::filesystem::path& name);

}  // namespace kobito
