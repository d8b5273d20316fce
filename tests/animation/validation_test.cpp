// Every validation error of a keyframe-set file, each produced by a file in data/, names the file,
// the line and the keyframe, and says what is wrong.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>

#include "kobito/animation/keyframe_set.hpp"
#include "kobito/config/data_dir.hpp"

namespace kobito::animation {
namespace {

struct Case {
  const char* file;
  int line;          // where the error points; 0: the file as a whole
  const char* what;  // the message, exactly
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

class Validation : public testing::TestWithParam<Case> {};

TEST_P(Validation, NamesFileLineAndKeyframe) {
  const Case& c = GetParam();
  const std::string path = std::string(KOBITO_TEST_DATA_DIR) + "/animation/" + c.file;
  auto r = LoadKeyframeSetFile(path);
  ASSERT_FALSE(r) << c.file << " loaded";
  const std::string where = c.line ? path + ":" + std::to_string(c.line) : path;
  EXPECT_EQ(r.error().where.substr(0, where.size()), where) << r.error().message();
  EXPECT_EQ(r.error().what, c.what) << r.error().message();
}

INSTANTIATE_TEST_SUITE_P(
    Files, Validation,
    testing::Values(
        Case{"empty.toml", 0, "set 'empty' has no keyframes"},
        Case{"unsorted.toml", 10,
             "set 'bad', keyframe 1: unsorted coordinates: z = 0.25 comes after z = 0.5; list "
             "keyframes in increasing order along each axis"},
        Case{"duplicate.toml", 10,
             "set 'bad', keyframe 1: duplicate coordinates: keyframe 0 is at the same point"},
        Case{"duplicate_wrap.toml", 12,
             "set 'bad', keyframe 2: duplicate coordinates: theta_x = 180 and theta_x = -180 are "
             "the same point on the wrapping axis theta_x"},
        Case{"out_of_range.toml", 9,
             "set 'bad', keyframe 1: theta_z = 120 is outside the axis range [-90, 90] deg"},
        Case{"unknown_joint.toml", 6, "set 'bad', keyframe 0: unknown joint 'tail'"},
        Case{"non_unit.toml", 6,
             "set 'bad', keyframe 0: joint 'head': quaternion must have unit norm (got "
             "1.019803903)"},
        Case{"nan.toml", 8, "element 0 is not a finite number"},
        Case{"holds_beside.toml", 13,
             "set 'bad', keyframe 2: gives no z coordinate, but keyframe 0 at the same point "
             "along the outer axes does; only a keyframe alone at its point can hold along z"},
        Case{"foreign_axis.toml", 7,
             "set 'bad', keyframe 0: placed along x, which is not one of the set's axes"},
        Case{"opposite.toml", 9,
             "set 'bad', keyframe 1: joint 'head' is turned 180 degrees or more from its "
             "rotation in keyframe 0; a set cannot blend between them"},
        Case{"misspelt.toml", 8, "unknown field (misspelt, or not used by this version)"}),
    [](const testing::TestParamInfo<Case>& p) {
      std::string name = p.param.file;
      return name.substr(0, name.find('.'));
    });

// The fuzz target's check, run deterministically under the sanitizers: mutated copies of the
// walk set give a set that evaluates or an error with a place, never a crash.
TEST(Validation, MutatedSetFilesGiveASetOrAnError) {
  const std::filesystem::path dir = DefaultDataDir() / "keyframes";
  auto space = LoadKeyframeSpace(dir / "kobito_space.toml");
  ASSERT_TRUE(space);
  auto model = LoadModel(space->model_file);
  ASSERT_TRUE(model);
  std::ifstream in(dir / "walk.toml");
  const std::string walk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::mt19937 rng(5);
  // No brackets or braces inserted: toml++ 3.3 (Debian 12) asserts in debug builds on some
  // of them (e.g. "[[}keyframe]]"), which is the config reader's to guard against.
  const std::string alphabet = "0123456789.-+=,\"' \nabcxyz_#";
  int accepted = 0;
  for (int i = 0; i < 100; ++i) {
    std::string text = walk;
    for (int m = 0; m <= i % 2; ++m) {  // one or two mutations
      const size_t at = rng() % text.size();
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0:
          text[at] = c;
          break;
        case 1:
          text.erase(at, 1 + rng() % 8);
          break;
        default:
          text.insert(at, 1, c);
          break;
      }
    }
    auto set = ParseKeyframeSet(text, dir / "mutated.toml", dir / "kobito_space.toml", *space,
                                model->skeleton);
    if (set) {
      ++accepted;
      Pose pose = RestPose(model->skeleton);
      EXPECT_TRUE((EvaluateJob{.set = &*set, .at = {0.3, 0.7, 1.0, -0.4}, .out = &pose}.Run()));
    } else {
      EXPECT_FALSE(set.error().where.empty()) << set.error().what;
    }
  }
  std::printf("  %d of 100 mutated files were still valid sets\n", accepted);
}

}  // namespace
}  // namespace kobito::animation
