// libFuzzer target for the keyframe-set reader and builder (the `fuzz` preset builds it):
//   scripts/fuzz, or build/fuzz/tests/animation/keyframe_set_fuzz CORPUS_DIR
//   config/default/keyframes
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "kobito/animation/keyframe_set.hpp"
#include "kobito/config/data_dir.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace kobito::animation;
  static const std::filesystem::path dir = kobito::DefaultDataDir() / "keyframes";
  static const KeyframeSpace space = *LoadKeyframeSpace(dir / "kobito_space.toml");
  static const Model model = *LoadModel(space.model_file);
  // Named as if it sat beside the real sets, so `space = "kobito_space.toml"` passes and the
  // builder runs.
  auto set = ParseKeyframeSet({reinterpret_cast<const char*>(data), size}, dir / "fuzz.toml",
                              dir / "kobito_space.toml", space, model.skeleton);
  if (set) {  // whatever it accepted must evaluate
    Pose pose = RestPose(model.skeleton);
    if (!EvaluateJob{.set = &*set, .at = {0.3, 0.7, 1.0, -0.4}, .out = &pose}.Run()) std::abort();
  }
  return 0;
}
