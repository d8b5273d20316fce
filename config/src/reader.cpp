// TOML reading on top of toml++ (no exceptions), keeping toml++ out of the public header.
#include "kobito/config/reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <sstream>

#include "kobito/config/regular_file.hpp"
#include "toml.hpp"

namespace kobito {
namespace detail {

struct ReaderState {
  std::filesystem::path path;
  toml::table root;
  std::optional<kobito::Error> first_error;
  std::map<const toml::table*, std::set<std::string, std::less<>>> used;
  std::map<const toml::table*, std::string> table_paths;  // every table handed to a reader
  std::map<std::string, std::string> resolved_paths;      // field path -> what Path() made of it
};

struct TableHandle {
  const toml::table* table = nullptr;  // null for a missing table: reads then fail quietly
  std::string path;                    // dotted path of this table, "" for the root
};

}  // namespace detail

namespace {

std::string Join(std::string_view prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  return fmt::format("{}.{}", prefix, key);
}

std::string FormatRange(const Range& r) {
  std::string lo = std::isinf(r.min) ? "" : fmt::format("{} {}", r.min_open ? ">" : ">=", r.min);
  std::string hi = std::isinf(r.max) ? "" : fmt::format("{} {}", r.max_open ? "<" : "<=", r.max);
  if (!lo.empty() && !hi.empty()) return lo + " and " + hi;
  return lo.empty() ? hi : lo;
}

bool InRange(double v, const Range& r) {
  if (!std::isfinite(v)) return false;
  if (r.min_open ? !(v > r.min) : !(v >= r.min)) return false;
  if (r.max_open ? !(v < r.max) : !(v <= r.max)) return false;
  return true;
}

std::optional<double> AsNumber(const toml::node* n) {
  if (!n) return std::nullopt;
  if (auto d = n->value_exact<double>()) return *d;
  if (auto i = n->value_exact<int64_t>()) return static_cast<double>(*i);
  return std::nullopt;
}

std::string TypeName(const toml::node* n) {
  switch (n->type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date or time";
  }
}

// The elements of the array `n` (field `key` of `r`), each converted by `element`, which records
// an error and returns nullopt for a bad one; any error gives an empty result.
template <class T, class Element>
std::vector<T> ArrayOf(TableReader& r, std::string_view key, const toml::node* n,
                       std::string_view what, Element element) {
  std::vector<T> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) {
    r.Error(key, fmt::format("expected an array of {}, found {}", what, TypeName(n)));
    return out;
  }
  for (size_t i = 0; i < a->size(); ++i) {
    std::optional<T> v = element(a->get(i), i);
    if (!v) return {};
    out.push_back(std::move(*v));
  }
  return out;
}

}  // namespace

TableReader::TableReader(std::shared_ptr<detail::ReaderState> state,
                         std::shared_ptr<detail::TableHandle> t)
    : state_(std::move(state)), table_(std::move(t)) {
  if (table_->table) state_->table_paths.emplace(table_->table, table_->path);
}

bool TableReader::ok() const { return !state_->first_error; }

// The file a node was written in: an overlay (LoadTomlOver) holds nodes of two files.
static std::string FileOf(const toml::node& n, const detail::ReaderState& s) {
  return n.source().path ? *n.source().path : s.path.string();
}

std::string TableReader::Where(std::string_view key) const {
  int line = 0;
  std::string where = state_->path.string();
  if (table_->table) {
    const toml::node* n = table_->table;
    if (!key.empty() && table_->table->get(key)) n = table_->table->get(key);
    line = static_cast<int>(n->source().begin.line);
    where = FileOf(*n, *state_);
  }
  if (line > 0) where += fmt::format(":{}", line);
  std::string field = key.empty() ? table_->path : Join(table_->path, key);
  if (!field.empty()) where += ": " + field;
  return where;
}

void TableReader::Error(std::string_view key, std::string what) {
  if (state_->first_error || !table_->table) return;
  std::string where = Where(key);
  state_->first_error = kobito::Error{std::move(where), std::move(what)};
}

bool TableReader::Has(std::string_view key) const {
  return table_->table && table_->table->contains(key);
}

std::vector<std::string> TableReader::Keys() const {
  std::vector<std::string> keys;
  if (!table_->table) return keys;
  for (auto&& [k, v] : *table_->table) keys.emplace_back(k.str());
  // toml++ keeps keys sorted; file order is what a user expects to see.
  std::ranges::sort(keys, [&](const std::string& a, const std::string& b) {
    auto sa = table_->table->get(a)->source().begin, sb = table_->table->get(b)->source().begin;
    return sa.line != sb.line ? sa.line < sb.line : sa.column < sb.column;
  });
  return keys;
}

// Marks `key` used and returns its node, or records "missing field" and returns null.
static const toml::node* Field(detail::ReaderState& s, detail::TableHandle& t, TableReader& r,
                               std::string_view key, bool required = true) {
  if (!t.table) return nullptr;
  s.used[t.table].emplace(key);
  const toml::node* n = t.table->get(key);
  if (!n && required) r.Error({}, fmt::format("missing field '{}'", key));
  return n;
}

double TableReader::Number(std::string_view key, Range range) {
  const toml::node* n = Field(*state_, *table_, *this, key);
  if (!n) return 0.0;
  auto v = AsNumber(n);
  if (!v) {
    Error(key, fmt::format("expected a number, found {}", TypeName(n)));
    return 0.0;
  }
  if (!std::isfinite(*v)) {
    Error(key, fmt::format("expected a finite number, found {}", *v));
    return 0.0;
  }
  if (!InRange(*v, range)) {
    Error(key, fmt::format("must be {} (got {})", FormatRange(range), *v));
    return 0.0;
  }
  return *v;
}

double TableReader::NumberOr(std::string_view key, double fallback, Range range) {
  if (!Has(key)) {
    Field(*state_, *table_, *this, key, false);
    return fallback;
  }
  return Number(key, range);
}

int TableReader::Integer(std::string_view key, Range range) {
  const toml::node* n = Field(*state_, *table_, *this, key);
  if (!n) return 0;
  auto v = n->value_exact<int64_t>();
  if (!v) {
    Error(key, fmt::format("expected an integer, found {}", TypeName(n)));
    return 0;
  }
  if (!InRange(static_cast<double>(*v), range)) {
    Error(key, fmt::format("must be {} (got {})", FormatRange(range), *v));
    return 0;
  }
  if (*v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
    Error(key, fmt::format("must be an integer from {} to {} (got {})",
                           std::numeric_limits<int>::min(), std::numeric_limits<int>::max(), *v));
    return 0;
  }
  return static_cast<int>(*v);
}

bool TableReader::Bool(std::string_view key) {
  const toml::node* n = Field(*state_, *table_, *this, key);
  if (!n) return false;
  auto v = n->value_exact<bool>();
  if (!v) Error(key, fmt::format("expected true or false, found {}", TypeName(n)));
  return v.value_or(false);
}

std::string TableReader::String(std::string_view key) {
  const toml::node* n = Field(*state_, *table_, *this, key);
  if (!n) return {};
  auto v = n->value_exact<std::string>();
  if (!v) Error(key, fmt::format("expected a string, found {}", TypeName(n)));
  return v.value_or(std::string{});
}

std::filesystem::path TableReader::Path(std::string_view key) {
  const std::filesystem::path written = String(key);
  if (!ok() || written.is_absolute()) return written;
  const std::filesystem::path resolved =
      std::filesystem::path(FileOf(*table_->table->get(key), *state_)).parent_path() / written;
  std::error_code ec;  // absolute() fails only without a working directory: then as it is
  const std::filesystem::path absolute = std::filesystem::absolute(resolved, ec);
  state_->resolved_paths[Join(table_->path, key)] = (ec ? resolved : absolute).string();
  return resolved;
}

std::string TableReader::Choice(std::string_view key, const std::vector<std::string>& choices) {
  std::string v = String(key);
  if (!ok() || std::ranges::find(choices, v) != choices.end()) return v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  Error(key, fmt::format("unknown value '{}' (expected one of: {})", v, list));
  return {};
}

std::vector<double> TableReader::NumberList(std::string_view key, Range range) {
  return ArrayOf<double>(
      *this, key, Field(*state_, *table_, *this, key), "numbers",
      [&](const toml::node* e, size_t i) -> std::optional<double> {
        auto v = AsNumber(e);
        if (!v)
          Error(key, fmt::format("element {} is not a number", i));
        else if (!std::isfinite(*v))
          Error(key, fmt::format("element {} is not a finite number", i));
        else if (!InRange(*v, range))
          Error(key, fmt::format("element {} must be {} (got {})", i, FormatRange(range), *v));
        else
          return v;
        return std::nullopt;
      });
}

std::vector<std::string> TableReader::StringList(std::string_view key) {
  return ArrayOf<std::string>(*this, key, Field(*state_, *table_, *this, key), "strings",
                              [&](const toml::node* e, size_t i) -> std::optional<std::string> {
                                auto v = e->value_exact<std::string>();
                                if (!v) Error(key, fmt::format("element {} is not a string", i));
                                return v;
                              });
}

glm::dvec2 TableReader::Vec2(std::string_view key, Range range) {
  auto v = NumberList(key, range);
  if (!ok()) return glm::dvec2(0.0);
  if (v.size() != 2) {
    Error(key, fmt::format("expected 2 numbers, found {}", v.size()));
    return glm::dvec2(0.0);
  }
  return {v[0], v[1]};
}

glm::dvec3 TableReader::Vec3(std::string_view key, Range range) {
  auto v = NumberList(key, range);
  if (!ok()) return glm::dvec3(0.0);
  if (v.size() != 3) {
    Error(key, fmt::format("expected 3 numbers [x, y, z], found {}", v.size()));
    return glm::dvec3(0.0);
  }
  return {v[0], v[1], v[2]};
}

glm::dquat TableReader::Quat(std::string_view key) {
  const glm::dquat identity(1.0, 0.0, 0.0, 0.0);
  auto v = NumberList(key);
  if (!ok()) return identity;
  if (v.size() != 4) {
    Error(key, fmt::format("expected 4 numbers [w, x, y, z], found {}", v.size()));
    return identity;
  }
  glm::dquat q(v[0], v[1], v[2], v[3]);
  double norm = std::sqrt(glm::dot(q, q));
  if (std::abs(norm - 1.0) > 1e-6) {
    Error(key, fmt::format("quaternion must have unit norm (got {:.9f})", norm));
    return identity;
  }
  return q;
}

std::vector<glm::dvec3> TableReader::Vec3List(std::string_view key, Range range) {
  return ArrayOf<glm::dvec3>(
      *this, key, Field(*state_, *table_, *this, key), "[x, y, z] points",
      [&](const toml::node* e, size_t i) -> std::optional<glm::dvec3> {
        const toml::array* p = e->as_array();
        std::optional<double> x, y, z;
        if (p && p->size() == 3)
          x = AsNumber(p->get(0)), y = AsNumber(p->get(1)), z = AsNumber(p->get(2));
        if (!(x && y && z && std::isfinite(*x) && std::isfinite(*y) && std::isfinite(*z)))
          Error(key, fmt::format("point {} is not three finite numbers [x, y, z]", i));
        else if (!InRange(*x, range) || !InRange(*y, range) || !InRange(*z, range))
          Error(key, fmt::format("point {}: every coordinate must be {}", i, FormatRange(range)));
        else
          return glm::dvec3(*x, *y, *z);
        return std::nullopt;
      });
}

TableReader TableReader::Table(std::string_view key) {
  auto child = std::make_shared<detail::TableHandle>();
  child->path = Join(table_->path, key);
  if (const toml::node* n = Field(*state_, *table_, *this, key)) {
    child->table = n->as_table();
    if (!child->table) Error(key, fmt::format("expected a table, found {}", TypeName(n)));
  }
  return TableReader(state_, child);
}

std::vector<TableReader> TableReader::TableArray(std::string_view key) {
  std::vector<TableReader> out;
  const toml::node* n = Field(*state_, *table_, *this, key, false);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) {
    Error(key, fmt::format("expected an array of tables ([[{}]]), found {}", key, TypeName(n)));
    return out;
  }
  for (size_t i = 0; i < a->size(); ++i) {
    auto child = std::make_shared<detail::TableHandle>();
    child->table = a->get(i)->as_table();
    child->path = fmt::format("{}[{}]", Join(table_->path, key), i);
    out.push_back(TableReader(state_, child));
  }
  return out;
}

TomlFile::TomlFile(std::shared_ptr<detail::ReaderState> state) : state_(std::move(state)) {}

std::string TomlFile::Text() const {
  toml::table copy = state_->root;
  for (const auto& [field, resolved] : state_->resolved_paths)
    if (auto* s = toml::at_path(copy, field).as_string()) *s = resolved;
  std::ostringstream out;
  out << toml::toml_formatter(
             copy, toml::toml_formatter::default_flags & ~toml::format_flags::allow_literal_strings)
      << '\n';
  return out.str();
}

const std::filesystem::path& TomlFile::path() const { return state_->path; }

TableReader TomlFile::root() {
  auto handle = std::make_shared<detail::TableHandle>();
  handle->table = &state_->root;
  return TableReader(state_, handle);
}

std::optional<Error> TomlFile::Finish() {
  if (state_->first_error) return state_->first_error;
  for (const auto& [table, path] : state_->table_paths) {
    const auto& used = state_->used[table];
    for (auto&& [k, v] : *table) {
      if (used.contains(k.str())) continue;
      std::string where =
          fmt::format("{}:{}: {}", FileOf(v, *state_), v.source().begin.line, Join(path, k.str()));
      return kobito::Error{where, "unknown field (misspelt, or not used by this version)"};
    }
  }
  return std::nullopt;
}

// The first byte sequence of `text` that is not UTF-8 (truncated, overlong, a surrogate, beyond
// U+10FFFF, a stray continuation byte) or is a control character TOML does not allow (all of
// C0 but tab, line feed and carriage return; DEL; C1), as "line:column: what"; columns count
// characters from 1.
static std::optional<std::string> BadCharacter(std::string_view text) {
  int line = 1, column = 1;
  for (size_t i = 0; i < text.size(); ++column) {
    const auto at = [&](size_t k) { return static_cast<unsigned char>(text[i + k]); };
    const unsigned b = at(0);
    const size_t len = b < 0x80             ? 1
                       : (b & 0xE0) == 0xC0 ? 2
                       : (b & 0xF0) == 0xE0 ? 3
                       : (b & 0xF8) == 0xF0 ? 4
                                            : 0;
    auto bad = [&](std::string_view what) { return fmt::format("{}:{}: {}", line, column, what); };
    if (len == 0) return bad(fmt::format("byte 0x{:02X} is not UTF-8 (save the file as UTF-8)", b));
    if (i + len > text.size()) return bad("the last character is cut off: not UTF-8");
    char32_t c = len == 1 ? b : b & (0x7F >> len);
    for (size_t k = 1; k < len; ++k) {
      if ((at(k) & 0xC0) != 0x80)
        return bad(fmt::format("byte 0x{:02X} does not continue a UTF-8 character", at(k)));
      c = c << 6 | (at(k) & 0x3F);
    }
    static constexpr char32_t kLeast[] = {0, 0, 0x80, 0x800, 0x10000};
    if (c < kLeast[len] || (c >= 0xD800 && c <= 0xDFFF) || c > 0x10FFFF)
      return bad(fmt::format("an invalid UTF-8 sequence (code point U+{:04X})", unsigned(c)));
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || (c >= 0x7F && c <= 0x9F))
      return bad(fmt::format("control character U+{:04X} (in a string, write it as \\u{:04X})",
                             unsigned(c), unsigned(c)));
    if (c == '\n') ++line, column = 0;
    i += len;
  }
  return std::nullopt;
}

Result<toml::table> detail::ParseTomlText(std::string_view text,
                                          const std::filesystem::path& name) {
  if (auto bad = BadCharacter(text)) {
    const size_t colon = bad->find(": ");
    return Fail(name.string() + ":" + bad->substr(0, colon), bad->substr(colon + 2));
  }
  auto parsed = toml::parse(text, name.string());
  if (!parsed) {
    const auto& e = parsed.error();
    return Fail(
        fmt::format("{}:{}:{}", name.string(), e.source().begin.line, e.source().begin.column),
        fmt::format("TOML syntax error: {}", e.description()));
  }
  return std::move(parsed).table();
}

Result<TomlFile> ParseToml(std::string_view text, const std::filesystem::path& name) {
  auto root = detail::ParseTomlText(text, name);
  if (!root) return std::unexpected(root.error());
  auto state = std::make_shared<detail::ReaderState>();
  state->path = name;
  state->root = *std::move(root);
  return TomlFile(std::move(state));
}

Result<TomlFile> LoadToml(const std::filesystem::path& path) {
  auto text = ReadRegularFile(path, kMaxTomlBytes);
  if (!text) return std::unexpected(text.error());
  return ParseToml(*text, path);
}

// `over`'s fields replace `base`'s, tables merged field by field. Nodes are moved, not copied:
// toml++ keeps a node's source (file, line) only when it is moved.
static void Overlay(toml::table& base, toml::table& over) {
  for (auto&& [key, node] : over) {
    toml::node* below = base.get(key);
    if (node.is_table() && below && below->is_table())
      Overlay(*below->as_table(), *node.as_table());
    else
      base.insert_or_assign(key, std::move(node));
  }
}

Result<TomlFile> LoadTomlOver(const std::filesystem::path& defaults,
                              const std::filesystem::path& path) {
  auto doc = LoadToml(path);
  if (!doc) return doc;
  std::error_code ec;
  if (std::filesystem::equivalent(defaults, path, ec)) return doc;
  auto base = LoadToml(defaults);
  if (!base) return base;
  Overlay(base->state_->root, doc->state_->root);
  base->state_->path = path;
  return base;
}

}  // namespace kobito
