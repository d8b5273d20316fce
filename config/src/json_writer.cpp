#include "kobito/config/json_writer.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <vector>

namespace kobito::json {
namespace {

// Plain printable ASCII needs no escape: most keys and values, written without nlohmann's
// serializer (which escapes the rest and checks UTF-8).
bool Plain(const std::string& s) {
  for (const char c : s)
    if (c < 0x20 || c > 0x7E || c == '"' || c == '\\') return false;
  return true;
}

class Writer {
 public:
  explicit Writer(const Style& style) : style_(style) {}

  Result<std::string> Run(const Json& doc) {
    Value(doc, 0);
    if (error_) return std::unexpected(*error_);
    return std::move(out_);
  }

 private:
  // A step of the path from the document to the value being written: a key or an index.
  struct Step {
    const std::string* key;
    size_t index;
  };

  void Fail(std::string what) {
    if (error_) return;
    std::string path;
    for (const Step& s : path_)
      path += s.key ? (path.empty() ? "" : ".") + *s.key : fmt::format("[{}]", s.index);
    error_ = Error{path.empty() ? "the document" : path, std::move(what)};
  }

  void String(const std::string& s) {
    if (Plain(s)) {
      out_ += '"';
      out_ += s;
      out_ += '"';
      return;
    }
    try {
      out_ += Json(s).dump();
    } catch (const Json::type_error&) {  // 316: invalid UTF-8
      Fail("not valid UTF-8 text");
    }
  }

  void Number(double x) {
    if (!std::isfinite(x)) return Fail(fmt::format("not a finite number ({})", x));
    if (style_.decimals < 0)
      fmt::format_to(std::back_inserter(out_), "{}", x);
    else
      fmt::format_to(std::back_inserter(out_), "{:.{}f}", x, style_.decimals);
  }

  // Before an element: the comma after the one before it, then a new line when pretty.
  void Next(bool first, int depth) {
    if (!first) out_ += style_.layout == Layout::kSpaced ? ", " : ",";
    Break(depth);
  }
  void Break(int depth) {
    if (style_.layout != Layout::kPretty) return;
    out_ += '\n';
    out_.append(size_t(2 * depth), ' ');
  }

  void Value(const Json& v, int depth) {
    if (error_) return;
    switch (v.type()) {
      case Json::value_t::object: {
        if (v.empty()) {
          out_ += "{}";
          return;
        }
        out_ += '{';
        bool first = true;
        for (auto it = v.begin(); it != v.end(); ++it) {
          const std::string& key = it.key();
          const Json& item = it.value();
          Next(first, depth + 1);
          first = false;
          path_.push_back({&key, 0});
          String(key);
          out_ += style_.layout == Layout::kCompact ? ":" : ": ";
          Value(item, depth + 1);
          path_.pop_back();
        }
        Break(depth);
        out_ += '}';
        return;
      }
      case Json::value_t::array: {
        if (v.empty()) {
          out_ += "[]";
          return;
        }
        out_ += '[';
        for (size_t i = 0; i < v.size(); ++i) {
          Next(i == 0, depth + 1);
          path_.push_back({nullptr, i});
          Value(v[i], depth + 1);
          path_.pop_back();
        }
        Break(depth);
        out_ += ']';
        return;
      }
      case Json::value_t::string:
        return String(v.get_ref<const std::string&>());
      case Json::value_t::boolean:
        out_ += v.get<bool>() ? "true" : "false";
        return;
      case Json::value_t::number_integer:
        fmt::format_to(std::back_inserter(out_), "{}", v.get<std::int64_t>());
        return;
      case Json::value_t::number_unsigned:
        fmt::format_to(std::back_inserter(out_), "{}", v.get<std::uint64_t>());
        return;
      case Json::value_t::number_float:
        return Number(v.get<double>());
      case Json::value_t::null:
        out_ += "null";
        return;
      case Json::value_t::binary:
      case Json::value_t::discarded:
        return Fail("not a JSON value");
    }
  }

  const Style& style_;
  std::string out_;
  std::vector<Step> path_;
  std::optional<Error> error_;
};

}  // namespace

Result<std::string> Write(const Json& doc, const Style& style, std::string_view context) {
  auto text = Writer(style).Run(doc);
  if (!text && !context.empty())
    return Fail(fmt::format("{}: {}", context, text.error().where), text.error().what);
  return text;
}

double Rounded(double x, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(x * scale) / scale;
}

}  // namespace kobito::json
