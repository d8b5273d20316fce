#include "kobito/tracking/layout_file.hpp"

#include <fmt/format.h>
#include <yaml.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <glm/gtc/quaternion.hpp>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include "families.hpp"
#include "kobito/config/reader.hpp"
#include "kobito/config/regular_file.hpp"

namespace kobito::tracking {
namespace {

// Shortest round-trip decimal that TOML reads as a float, without an exponent where twenty
// decimals are enough (-0.0000083, not -8.3e-06).
std::string Num(double v) {
  v += 0.0;  // no negative zero
  std::string s = fmt::format("{}", v);
  for (int digits = 1; s.find('e') != std::string::npos && digits <= 20; ++digits) {
    std::string fixed = fmt::format("{:.{}f}", v, digits);
    if (std::strtod(fixed.c_str(), nullptr) == v) s = fixed;
  }
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

// A parsed YAML document (libyaml) and what the messages about it need.
class Yaml {
 public:
  static Result<std::unique_ptr<Yaml>> Load(const std::filesystem::path& file) {
    auto text = ReadRegularFile(file, kMaxTomlBytes);
    if (!text) return std::unexpected(text.error());
    auto y = std::unique_ptr<Yaml>(new Yaml(file.string()));
    yaml_parser_t parser;
    yaml_parser_initialize(&parser);
    yaml_parser_set_input_string(&parser, reinterpret_cast<const unsigned char*>(text->data()),
                                 text->size());
    const bool loaded = yaml_parser_load(&parser, &y->doc_);
    std::optional<Error> error;
    if (!loaded)
      error = Error{fmt::format("{}:{}:{}", y->file_, parser.problem_mark.line + 1,
                                parser.problem_mark.column + 1),
                    fmt::format("YAML syntax error: {}{}{}", parser.problem ? parser.problem : "",
                                parser.context ? ", " : "", parser.context ? parser.context : "")};
    yaml_parser_delete(&parser);
    if (error) return std::unexpected(*error);
    y->loaded_ = true;
    return y;
  }
  ~Yaml() {
    if (loaded_) yaml_document_delete(&doc_);
  }
  Yaml(const Yaml&) = delete;
  Yaml& operator=(const Yaml&) = delete;

  yaml_node_t* Root() { return yaml_document_get_root_node(&doc_); }
  std::string Where(const yaml_node_t* n, std::string_view field) const {
    return fmt::format("{}:{}: {}", file_, n->start_mark.line + 1, field);
  }
  const std::string& file() const { return file_; }

  std::vector<yaml_node_t*> Items(yaml_node_t* seq) {
    std::vector<yaml_node_t*> out;
    for (yaml_node_item_t* i = seq->data.sequence.items.start; i < seq->data.sequence.items.top;
         ++i)
      out.push_back(yaml_document_get_node(&doc_, *i));
    return out;
  }
  // The map's fields in file order: key text and value node.
  std::vector<std::pair<std::string, yaml_node_t*>> Fields(yaml_node_t* map) {
    std::vector<std::pair<std::string, yaml_node_t*>> out;
    for (yaml_node_pair_t* p = map->data.mapping.pairs.start; p < map->data.mapping.pairs.top;
         ++p) {
      yaml_node_t* key = yaml_document_get_node(&doc_, p->key);
      out.push_back({key->type == YAML_SCALAR_NODE ? Text(key) : std::string("?"),
                     yaml_document_get_node(&doc_, p->value)});
    }
    return out;
  }
  static std::string Text(const yaml_node_t* scalar) {
    return {reinterpret_cast<const char*>(scalar->data.scalar.value), scalar->data.scalar.length};
  }

 private:
  explicit Yaml(std::string file) : file_(std::move(file)) {}
  std::string file_;
  yaml_document_t doc_{};
  bool loaded_ = false;
};

const char* KindOf(const yaml_node_t* n) {
  return n->type == YAML_MAPPING_NODE ? "a map" : n->type == YAML_SEQUENCE_NODE ? "a list" : "text";
}

Result<void> Expect(Yaml& y, const yaml_node_t* n, yaml_node_type_t type, std::string_view field) {
  if (n->type == type) return {};
  return Fail(y.Where(n, field), fmt::format("expected {}, found {}",
                                             type == YAML_MAPPING_NODE ? "a map {key: value, ...}"
                                             : type == YAML_SEQUENCE_NODE ? "a list [...]"
                                                                          : "a number",
                                             KindOf(n)));
}

Result<double> Number(Yaml& y, const yaml_node_t* n, std::string_view field) {
  if (auto ok = Expect(y, n, YAML_SCALAR_NODE, field); !ok) return std::unexpected(ok.error());
  const std::string text = Yaml::Text(n);
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    return Fail(y.Where(n, field), fmt::format("expected a finite number, found '{}'", text));
  return v;
}

// One entry of a bundle's layout, converted to this project's tag frame.
Result<TagPlacement> ReadTag(Yaml& y, yaml_node_t* entry, const std::string& path) {
  if (auto ok = Expect(y, entry, YAML_MAPPING_NODE, path); !ok) return std::unexpected(ok.error());
  // apriltag_ros's defaults: x, y, z 0; qw 1, qx, qy, qz 0; id and size required.
  std::map<std::string, double, std::less<>> v{{"x", 0},  {"y", 0},  {"z", 0}, {"qw", 1},
                                               {"qx", 0}, {"qy", 0}, {"qz", 0}};
  std::optional<double> id, size;
  for (const auto& [key, node] : y.Fields(entry)) {
    const std::string field = path + "." + key;
    auto number = Number(y, node, field);
    if (!number) return std::unexpected(number.error());
    if (key == "id") {
      if (*number < 0 || *number != std::floor(*number) || *number > 1e6)
        return Fail(y.Where(node, field),
                    fmt::format("expected a tag id (an integer >= 0), found {}", *number));
      id = *number;
    } else if (key == "size") {
      if (*number < 0.005 || *number > 2.0)
        return Fail(y.Where(node, field),
                    fmt::format("must be >= 0.005 and <= 2 m (got {})", *number));
      size = *number;
    } else if (auto it = v.find(key); it != v.end()) {
      it->second = *number;
    } else {
      return Fail(y.Where(node, field),
                  "unknown field (a bundle's tag has id, size, x, y, z, qw, qx, qy, qz)");
    }
  }
  if (!id) return Fail(y.Where(entry, path), "missing field 'id'");
  if (!size) return Fail(y.Where(entry, path), "missing field 'size'");
  glm::dquat q(v["qw"], v["qx"], v["qy"], v["qz"]);
  const double norm = std::sqrt(glm::dot(q, q));
  if (std::abs(norm - 1.0) > 1e-3)  // hand-written to four digits is within 1e-4
    return Fail(y.Where(entry, path + ".qw"),
                fmt::format("qw, qx, qy, qz must be a unit quaternion (norm {:.6f})", norm));
  // apriltag_ros: x right, y up the tag, z out of it; here: y down, z in. Rx(180 deg) = (0, 1, 0,
  // 0).
  const glm::dquat ros_to_project(0.0, 1.0, 0.0, 0.0);
  TagPlacement tag;
  tag.id = int(*id);
  tag.size_m = *size;
  tag.T_object_tag.p = {v["x"], v["y"], v["z"]};
  tag.T_object_tag.q = glm::normalize(q / norm * ros_to_project);
  return tag;
}

}  // namespace

std::string TagLayoutToml(const TagLayout& layout, std::string_view header,
                          std::span<const std::string> notes) {
  std::string out;
  size_t start = 0;
  while (start <= header.size()) {
    const size_t end = std::min(header.find('\n', start), header.size());
    out += fmt::format("# {}\n", header.substr(start, end - start));
    start = end + 1;
  }
  out += fmt::format("name = \"{}\"\nfamily = \"{}\"\n", layout.name, layout.family);
  for (size_t i = 0; i < layout.tags.size(); ++i) {
    const TagPlacement& t = layout.tags[i];
    const glm::dquat q = t.T_object_tag.q.w < 0 ? -t.T_object_tag.q : t.T_object_tag.q;
    const glm::dvec3& p = t.T_object_tag.p;
    out +=
        fmt::format("\n[[tag]]{}\nid = {}\nsize_m = {}\np = [{}, {}, {}]\nq = [{}, {}, {}, {}]\n",
                    i < notes.size() ? "  # " + notes[i] : "", t.id, Num(t.size_m), Num(p.x),
                    Num(p.y), Num(p.z), Num(q.w), Num(q.x), Num(q.y), Num(q.z));
  }
  return out;
}

Result<TagLayout> ImportAprilTagRosBundle(const std::filesystem::path& yaml,
                                          std::string_view bundle, std::string_view family,
                                          std::string_view name) {
  auto loaded = Yaml::Load(yaml);
  if (!loaded) return std::unexpected(loaded.error());
  Yaml& y = **loaded;
  const FamilyPtr codes = CreateFamily(family);
  if (!codes) return Fail("--family", fmt::format("unknown tag family '{}'", family));
  yaml_node_t* root = y.Root();
  if (!root || root->type != YAML_MAPPING_NODE)
    return Fail(y.file(),
                "not an apriltag_ros tags file: expected a map with tag_bundles (and "
                "standalone_tags) at the top level");
  yaml_node_t* bundles = nullptr;
  for (const auto& [key, node] : y.Fields(root))
    if (key == "tag_bundles") bundles = node;
  if (!bundles || (bundles->type == YAML_SEQUENCE_NODE && y.Items(bundles).empty()))
    return Fail(y.file(),
                "tag_bundles: no tag bundle in the file (standalone_tags have no poses relative "
                "to each other, so they make no layout: describe the object's tags as a bundle)");
  if (auto ok = Expect(y, bundles, YAML_SEQUENCE_NODE, "tag_bundles"); !ok)
    return std::unexpected(ok.error());

  // The bundle asked for: by name, or the only one.
  yaml_node_t* chosen = nullptr;
  std::string chosen_path, chosen_name;
  std::vector<std::string> names;
  const std::vector<yaml_node_t*> items = y.Items(bundles);
  for (size_t i = 0; i < items.size(); ++i) {
    const std::string path = fmt::format("tag_bundles[{}]", i);
    if (auto ok = Expect(y, items[i], YAML_MAPPING_NODE, path); !ok)
      return std::unexpected(ok.error());
    std::string bundle_name;
    for (const auto& [key, node] : y.Fields(items[i]))
      if (key == "name" && node->type == YAML_SCALAR_NODE) bundle_name = Yaml::Text(node);
    names.push_back(bundle_name.empty() ? fmt::format("#{} (unnamed)", i) : bundle_name);
    if ((bundle.empty() && items.size() == 1) || (!bundle.empty() && bundle_name == bundle))
      chosen = items[i], chosen_path = path, chosen_name = bundle_name;
  }
  if (!chosen)
    return Fail(y.Where(bundles, "tag_bundles"),
                bundle.empty() ? fmt::format("{} bundles ({}): choose one with --bundle NAME",
                                             items.size(), fmt::join(names, ", "))
                               : fmt::format("no bundle named '{}' (the file has: {})", bundle,
                                             fmt::join(names, ", ")));

  TagLayout layout;
  layout.name = !name.empty() ? std::string(name) : chosen_name.empty() ? "bundle" : chosen_name;
  layout.family = std::string(family);
  yaml_node_t* entries = nullptr;
  for (const auto& [key, node] : y.Fields(chosen)) {
    if (key == "layout")
      entries = node;
    else if (key != "name")
      return Fail(y.Where(node, chosen_path + "." + key),
                  "unknown field (a bundle has name and layout)");
  }
  if (!entries) return Fail(y.Where(chosen, chosen_path), "missing field 'layout'");
  if (auto ok = Expect(y, entries, YAML_SEQUENCE_NODE, chosen_path + ".layout"); !ok)
    return std::unexpected(ok.error());
  std::set<int> seen;
  const std::vector<yaml_node_t*> tags = y.Items(entries);
  for (size_t i = 0; i < tags.size(); ++i) {
    const std::string path = fmt::format("{}.layout[{}]", chosen_path, i);
    auto tag = ReadTag(y, tags[i], path);
    if (!tag) return std::unexpected(tag.error());
    if (tag->id >= int(codes->ncodes))
      return Fail(y.Where(tags[i], path + ".id"),
                  fmt::format("{} has ids 0..{}", family, codes->ncodes - 1));
    if (!seen.insert(tag->id).second)
      return Fail(y.Where(tags[i], path + ".id"),
                  fmt::format("tag {} appears twice in the bundle", tag->id));
    layout.tags.push_back(*tag);
  }
  if (layout.tags.empty())
    return Fail(y.Where(entries, chosen_path + ".layout"), "the bundle has no tags");
  return layout;
}

}  // namespace kobito::tracking
