// glTF loading through tinygltf (Debian's shared libtinygltf); tinygltf types stay in this file.
#include "kobito/animation/model.hpp"

#include <fmt/format.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <optional>

#include "kobito/config/regular_file.hpp"

namespace kobito::animation {
namespace {

// The bytes of element i of an accessor, or null when the accessor does not fit its buffer.
const unsigned char* Element(const tinygltf::Model& m, const tinygltf::Accessor& a, size_t i) {
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m.bufferViews.size())) return nullptr;
  const tinygltf::BufferView& view = m.bufferViews[a.bufferView];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(m.buffers.size())) return nullptr;
  const size_t size = static_cast<size_t>(tinygltf::GetComponentSizeInBytes(a.componentType)) *
                      static_cast<size_t>(tinygltf::GetNumComponentsInType(a.type));
  const size_t stride = view.byteStride ? view.byteStride : size;
  // Each step subtracts from a size already known to fit, so offsets near 2^64 cannot wrap.
  const std::vector<unsigned char>& data = m.buffers[view.buffer].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset ||
      a.byteOffset > view.byteLength || (stride && i > (view.byteLength - a.byteOffset) / stride))
    return nullptr;
  const size_t in_view = a.byteOffset + i * stride;
  if (size > view.byteLength - in_view) return nullptr;
  return data.data() + view.byteOffset + in_view;
}

std::optional<std::vector<glm::dvec3>> ReadVec3(const tinygltf::Model& m, int index) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size())) return std::nullopt;
  const tinygltf::Accessor& a = m.accessors[index];
  if (a.type != TINYGLTF_TYPE_VEC3 || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    return std::nullopt;
  std::vector<glm::dvec3> out;
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = Element(m, a, i);
    if (!p) return std::nullopt;
    float v[3];
    std::memcpy(v, p, sizeof v);
    out.emplace_back(v[0], v[1], v[2]);
  }
  return out;
}

std::optional<std::vector<uint32_t>> ReadIndices(const tinygltf::Model& m, int index) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size())) return std::nullopt;
  const tinygltf::Accessor& a = m.accessors[index];
  if (a.type != TINYGLTF_TYPE_SCALAR) return std::nullopt;
  std::vector<uint32_t> out;
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = Element(m, a, i);
    if (!p) return std::nullopt;
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        out.push_back(*p);
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, sizeof v);
        out.push_back(v);
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, sizeof v);
        out.push_back(v);
        break;
      }
      default:
        return std::nullopt;
    }
  }
  return out;
}

std::optional<std::vector<double>> ReadFloats(const tinygltf::Model& m, int index, int type) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size())) return std::nullopt;
  const tinygltf::Accessor& a = m.accessors[index];
  if (a.type != type || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) return std::nullopt;
  const int n = tinygltf::GetNumComponentsInType(type);
  std::vector<double> out;
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = Element(m, a, i);
    if (!p) return std::nullopt;
    for (int c = 0; c < n; ++c) {
      float v;
      std::memcpy(&v, p + c * sizeof v, sizeof v);
      out.push_back(v);
    }
  }
  return out;
}

// Joints below the root a model may nest (a character has a handful); deeper is refused before
// the depth-first walk could exhaust the stack.
constexpr int kMaxJointDepth = 64;

// Appends node `n` and its subtree to `model`, depth first. Returns an error text or nullopt.
std::optional<std::string> AddJoint(const tinygltf::Model& g, int n, int parent, Model& model,
                                    int depth) {
  if (n < 0 || n >= static_cast<int>(g.nodes.size()))
    return fmt::format("node {} does not exist", n);
  if (depth > static_cast<int>(g.nodes.size()))
    return fmt::format("node {} is its own ancestor", n);
  if (depth > kMaxJointDepth)
    return fmt::format("node {}: the joint chain is deeper than {} joints", n, kMaxJointDepth);
  const tinygltf::Node& node = g.nodes[n];
  const std::string name = node.name.empty() ? fmt::format("node{}", n) : node.name;
  if (model.skeleton.Find(name) >= 0)
    return fmt::format("node '{}': two joints share this name", name);
  if (!node.scale.empty() || !node.matrix.empty() || node.skin >= 0)
    return fmt::format(
        "node '{}': scale, matrix and skins are not supported (rigid mesh per joint)", name);
  Skeleton& s = model.skeleton;
  s.names.push_back(name);
  s.parents.push_back(parent);
  const auto& t = node.translation;
  s.rest_translations_m.push_back(t.size() == 3 ? glm::dvec3(t[0], t[1], t[2]) : glm::dvec3(0.0));
  const auto& r = node.rotation;  // glTF order x, y, z, w
  s.rest_rotations.push_back(r.size() == 4 ? glm::normalize(glm::dquat(r[3], r[0], r[1], r[2]))
                                           : glm::dquat(1.0, 0.0, 0.0, 0.0));
  JointMesh mesh;
  if (node.mesh >= 0) {
    if (node.mesh >= static_cast<int>(g.meshes.size()))
      return fmt::format("node '{}': mesh {} does not exist", name, node.mesh);
    for (const tinygltf::Primitive& p : g.meshes[node.mesh].primitives) {
      if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1)
        return fmt::format("node '{}': only triangle meshes are supported", name);
      auto pos = p.attributes.find("POSITION");
      auto nrm = p.attributes.find("NORMAL");
      auto positions = pos == p.attributes.end() ? std::nullopt : ReadVec3(g, pos->second);
      auto normals = nrm == p.attributes.end() ? std::nullopt : ReadVec3(g, nrm->second);
      auto indices = ReadIndices(g, p.indices);
      if (!positions || !normals || !indices || normals->size() != positions->size())
        return fmt::format("node '{}': a primitive needs float POSITION and NORMAL and indices",
                           name);
      const auto base = static_cast<uint32_t>(mesh.positions_m.size());
      for (uint32_t i : *indices) {
        if (i >= positions->size())
          return fmt::format("node '{}': index {} is past the last vertex", name, i);
        mesh.indices.push_back(base + i);
      }
      mesh.positions_m.insert(mesh.positions_m.end(), positions->begin(), positions->end());
      mesh.normals.insert(mesh.normals.end(), normals->begin(), normals->end());
    }
  }
  model.meshes.push_back(std::move(mesh));
  const int self = static_cast<int>(s.size()) - 1;
  for (int child : node.children)
    if (auto err = AddJoint(g, child, self, model, depth + 1)) return err;
  return std::nullopt;
}

// tinygltf's file reader for the model and every buffer and image it names: only regular files
// of at most kMaxGltfFileBytes (a folder or a device would exhaust memory).
constexpr std::uintmax_t kMaxGltfFileBytes = std::uintmax_t{256} << 20;
bool ReadGltfFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                  void*) {
  auto bytes = ReadRegularFile(path, kMaxGltfFileBytes);
  if (!bytes) {
    if (err) *err += bytes.error().what;  // tinygltf names the file itself
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}

Result<tinygltf::Model> LoadGltf(const std::filesystem::path& file) {
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({.FileExists = &tinygltf::FileExists,
                         .ExpandFilePath = &tinygltf::ExpandFilePath,
                         .ReadWholeFile = &ReadGltfFile,
                         .WriteWholeFile = &tinygltf::WriteWholeFile,
                         .user_data = nullptr});
  tinygltf::Model g;
  std::string err, warn;
  const bool binary = file.extension() == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&g, &err, &warn, file.string())
                         : loader.LoadASCIIFromFile(&g, &err, &warn, file.string());
  if (!ok)
    return Fail(file.string(), fmt::format("cannot load glTF: {}", err.empty() ? warn : err));
  return g;
}

}  // namespace

struct GltfAnimations::Impl {
  std::filesystem::path file;
  tinygltf::Model gltf;
};

Result<GltfAnimations> GltfAnimations::Load(const std::filesystem::path& file) {
  auto g = LoadGltf(file);
  if (!g) return std::unexpected(g.error());
  GltfAnimations out;
  out.impl_ = std::make_shared<const Impl>(Impl{file, std::move(*g)});
  return out;
}

Result<GltfAnimations::Sample> GltfAnimations::At(std::string_view name, double time_s) const {
  const tinygltf::Model& g = impl_->gltf;
  const std::string where = impl_->file.string();
  auto anim = std::ranges::find_if(g.animations, [&](const auto& a) { return a.name == name; });
  if (anim == g.animations.end()) return Fail(where, fmt::format("no animation named '{}'", name));
  Sample out;
  for (const tinygltf::AnimationChannel& ch : anim->channels) {
    const bool rotation = ch.target_path == "rotation";
    if (!rotation && ch.target_path != "translation") continue;  // scale, weights: not posed
    if (ch.target_node < 0 || ch.target_node >= static_cast<int>(g.nodes.size()) ||
        ch.sampler < 0 || ch.sampler >= static_cast<int>(anim->samplers.size()))
      return Fail(where, fmt::format("animation '{}': a channel points nowhere", name));
    const tinygltf::AnimationSampler& s = anim->samplers[ch.sampler];
    const std::string& node = g.nodes[ch.target_node].name;
    if (s.interpolation != "LINEAR" && s.interpolation != "STEP")
      return Fail(where, fmt::format("animation '{}', node '{}': {} interpolation is not "
                                     "supported (bake the animation with linear keys)",
                                     name, node, s.interpolation));
    const size_t n = rotation ? 4 : 3;
    auto times = ReadFloats(g, s.input, TINYGLTF_TYPE_SCALAR);
    auto values = ReadFloats(g, s.output, rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3);
    if (!times || !values || times->empty() || values->size() != times->size() * n)
      return Fail(where, fmt::format("animation '{}', node '{}': unreadable {} keys", name, node,
                                     ch.target_path));
    // The keys around time_s, clamped to the first and the last.
    const std::vector<double>& t = *times;
    const size_t after = std::ranges::upper_bound(t, time_s) - t.begin();
    const size_t lo = after == 0 ? 0 : after - 1, hi = std::min(after, t.size() - 1);
    const double w = s.interpolation == "STEP" || hi == lo
                         ? 0.0
                         : std::clamp((time_s - t[lo]) / (t[hi] - t[lo]), 0.0, 1.0);
    const double* a = &(*values)[lo * n];
    const double* b = &(*values)[hi * n];
    if (rotation) {  // glTF order x, y, z, w
      const glm::dquat qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
      out.rotations.emplace_back(node, glm::slerp(qa, qb, w));
    } else {
      out.translations.emplace_back(
          node, glm::mix(glm::dvec3(a[0], a[1], a[2]), glm::dvec3(b[0], b[1], b[2]), w));
    }
  }
  return out;
}

Result<Model> LoadModel(const std::filesystem::path& file) {
  auto loaded = LoadGltf(file);
  if (!loaded) return std::unexpected(loaded.error());
  const tinygltf::Model& g = *loaded;
  const int scene = g.defaultScene >= 0 ? g.defaultScene : 0;
  if (scene >= static_cast<int>(g.scenes.size()) || g.scenes[scene].nodes.size() != 1)
    return Fail(file.string(), "the scene must have exactly one root node (the root joint)");
  Model model;
  if (auto why = AddJoint(g, g.scenes[scene].nodes[0], -1, model, 0))
    return Fail(file.string(), *why);
  return model;
}

}  // namespace kobito::animation
