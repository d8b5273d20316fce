// libFuzzer target for the glTF loading of the character model (LoadModel) and of keyframe
// poses (GltfAnimations): the input is written as a .glb file when it starts with the binary
// magic "glTF", as a .gltf file otherwise (buffers then come as data: URIs; a file URI names
// nothing beside it). Any bytes must give a model whose skeleton and meshes hold together, or an
// error naming the file.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz/scratch_file.hpp"
#include "kobito/animation/model.hpp"

namespace {

using namespace kobito::animation;

bool HoldsTogether(const Model& m) {
  const Skeleton& s = m.skeleton;
  if (s.size() == 0 || s.parents.size() != s.size() || m.meshes.size() != s.size() ||
      s.parents[0] != -1)
    return false;
  for (size_t i = 1; i < s.size(); ++i)
    if (s.parents[i] < 0 || s.parents[i] >= static_cast<int>(i)) return false;
  for (const JointMesh& mesh : m.meshes) {
    if (mesh.normals.size() != mesh.positions_m.size()) return false;
    for (uint32_t i : mesh.indices)
      if (i >= mesh.positions_m.size()) return false;
  }
  std::vector<glm::dmat4> transforms(s.size());
  BodyTransforms(s, RestPose(s), transforms);
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path gltf = kobito::fuzz::ScratchDir() / "model.gltf";
  static const std::filesystem::path glb = kobito::fuzz::ScratchDir() / "model.glb";
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::filesystem::path& file = binary ? glb : gltf;
  kobito::fuzz::WriteInput(file, data, size);
  auto model = LoadModel(file);
  if (model ? !HoldsTogether(*model) : model.error().where != file.string()) std::abort();
  if (auto anims = GltfAnimations::Load(file)) {
    // The seeds' animation name, at times before, inside and after its keys.
    for (double t : {-1.0, 0.0, 0.37, 1.0, 1e9}) (void)anims->At("kick", t);
  }
  return 0;
}
