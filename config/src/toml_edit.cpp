// Replacing one table of a TOML file by the parser's source positions (toml_edit.hpp). toml++
// gives every table the line of the header that opened it and every value the lines from its
// key to its last character; the file is then cut into whole lines: a key, the `=` and the start
// of its value share one line, and a header or a value ends its line.
#include "kobito/config/toml_edit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>
#include <vector>

#include "toml.hpp"

namespace kobito {
namespace {

// The text of a line without the blanks before it (and the BOM of the first line).
std::string_view Content(std::string_view line) {
  if (line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
  const size_t start = line.find_first_not_of(" \t");
  return start == std::string_view::npos ? std::string_view{} : line.substr(start);
}
bool IsBlank(std::string_view line) {
  return Content(line).find_first_not_of("\r\n") == std::string_view::npos;
}

// The array opened by [[name]] headers (its elements tables of their own header), not a value.
bool IsArrayOfTables(const toml::array& a) {
  return !a.empty() && a.front().is_table() && !a.front().as_table()->is_inline();
}

// The line (1-based) of every table under `node` that a header can have opened: tables that are
// not inline (a table made by a dotted key is on its key's line, which is no header).
void TableLines(const toml::node& node, std::set<int>& lines) {
  if (const auto* table = node.as_table()) {
    if (table->is_inline()) return;
    lines.insert(int(table->source().begin.line));
    for (auto&& [key, child] : *table) TableLines(child, lines);
  } else if (const auto* array = node.as_array(); array && IsArrayOfTables(*array)) {
    for (auto&& element : *array) TableLines(element, lines);
  }
}

// The first and last line of every key/value pair under `node`.
void ValueSpans(const toml::node& node, std::vector<std::pair<int, int>>& spans) {
  const auto* table = node.as_table();
  const auto* array = node.as_array();
  if (table && !table->is_inline()) {
    for (auto&& [key, child] : *table) ValueSpans(child, spans);
  } else if (array && IsArrayOfTables(*array)) {
    for (auto&& element : *array) ValueSpans(element, spans);
  } else {
    spans.emplace_back(int(node.source().begin.line), int(node.source().end.line));
  }
}

}  // namespace

Result<std::string> ReplaceTomlTable(std::string_view text, const std::filesystem::path& file,
                                     std::string_view name, std::string_view table) {
  auto root = detail::ParseTomlText(text, file);
  if (!root) return std::unexpected(root.error());

  std::vector<std::string_view> lines;  // lines[i] is line i + 1, with its line end
  for (size_t at = 0; at < text.size();) {
    const size_t end = std::min(text.find('\n', at), text.size() - 1) + 1;
    lines.push_back(text.substr(at, end - at));
    at = end;
  }
  const int count = int(lines.size());
  auto line = [&](int number) { return lines[size_t(number - 1)]; };

  // Lines inside a multi-line value (a string or an array): text, whatever they look like.
  std::vector<std::pair<int, int>> spans;
  ValueSpans(*root, spans);
  std::vector<bool> inside(size_t(count) + 2, false);
  for (auto [first, last] : spans)
    for (int n = first + 1; n <= last && n <= count; ++n) inside[size_t(n)] = true;
  auto is_header = [&](int n) { return !inside[size_t(n)] && Content(line(n)).starts_with('['); };
  auto is_comment = [&](int n) { return !inside[size_t(n)] && Content(line(n)).starts_with('#'); };

  std::set<int> headers, own_headers;  // every header line; those of `name`'s tables
  for (auto&& [key, node] : *root) {
    TableLines(node, key.str() == name ? own_headers : headers);
  }
  std::erase_if(own_headers, [&](int n) { return !is_header(n); });
  std::erase_if(headers, [&](int n) { return !is_header(n); });
  headers.insert(own_headers.begin(), own_headers.end());

  std::vector<bool> dropped(size_t(count) + 2, false);
  for (const int header : own_headers) {
    // To the next header, less the comment lines right above it.
    const auto next = headers.upper_bound(header);
    int end = next == headers.end() ? count + 1 : *next;
    while (end - 1 > header && is_comment(end - 1)) --end;
    for (int n = header; n < end; ++n) dropped[size_t(n)] = true;
  }
  if (const toml::node* own = root->get(name)) {
    spans.clear();
    ValueSpans(*own, spans);
    for (auto [first, last] : spans)
      for (int n = first; n <= last && n <= count; ++n) dropped[size_t(n)] = true;
  }

  const bool crlf = !lines.empty() && lines.front().ends_with("\r\n");
  const std::string_view eol = crlf ? "\r\n" : "\n";
  std::string section;
  for (const char c : table) c == '\n' ? section += eol : section += c;
  if (!section.ends_with('\n')) section += eol;

  // In the first [name] header's place, or at the end after one blank line.
  const int place = own_headers.empty() ? count + 1 : *own_headers.begin();
  std::vector<std::string_view> before, after;
  for (int n = 1; n <= count; ++n)
    if (!dropped[size_t(n)]) (n < place ? before : after).push_back(line(n));
  std::string out;
  if (own_headers.empty())
    while (!before.empty() && IsBlank(before.back())) before.pop_back();
  for (std::string_view kept : before) out += kept;
  if (!out.empty() && !out.ends_with('\n')) out += eol;
  if (own_headers.empty() && !out.empty()) out += eol;
  out += section;
  if (!after.empty()) out += eol;
  for (std::string_view kept : after) out += kept;
  if (text.starts_with("\xEF\xBB\xBF") && !out.starts_with("\xEF\xBB\xBF"))
    out.insert(0, "\xEF\xBB\xBF");
  if (auto check = detail::ParseTomlText(out, file); !check)
    return Fail(file.string(), fmt::format("cannot save [{}]: the file would not be valid TOML "
                                           "({})",
                                           name, check.error().message()));
  return out;
}

}  // namespace kobito
