// The one writer of every JSON the program writes (state log, pose log, summaries, reports): a
// document is built as a nlohmann::ordered_json, whose keys keep the order they were added in,
// and written in one of three layouts. Strings are escaped by nlohmann (text that is not UTF-8 is
// refused); a number that is NaN or infinite is refused with the path of its field, so no file
// ever holds `nan` or `inf`. Numbers are printed as fmt prints them: integers as integers,
// floating-point numbers in their shortest exact round-trip form ("{}": 0.1, 2, 1e+308) or with a
// fixed count of decimals ("{:.6f}"), so equal numbers give equal bytes.
//
//   json::Json line = {{"frame", 12}, {"p", {x, y, z}}, {"name", name}};
//   auto text = json::Write(line, {.layout = json::Layout::kSpaced});  // Result<std::string>
//   if (!text) ...  // text.error(): where "p[1]", what "not a finite number (nan)"
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "kobito/config/error.hpp"

namespace kobito::json {

using Json = nlohmann::ordered_json;

enum class Layout {
  kCompact,  // {"a":1,"b":[1,2]}
  kSpaced,   // {"a": 1, "b": [1, 2]}
  kPretty,   // one value per line, indented by 2 (as nlohmann's dump(2))
};

struct Style {
  Layout layout = Layout::kCompact;
  int decimals = -1;  // of every floating-point number; -1: the shortest round-trip form
};

// The document as text (no trailing newline), or the first field that cannot be written: Error
// where = its path ("kobitos[2].q[0]"), after `context` if given ("the pose log: frame 12:
// can.q[1]"), what = why.
Result<std::string> Write(const Json& doc, const Style& style, std::string_view context = {});

// `x` rounded to `decimals` decimals, for a figure whose precision is its meaning (written in
// the shortest form, 9.96666 with 3 gives 9.967).
double Rounded(double x, int decimals);

}  // namespace kobito::json
