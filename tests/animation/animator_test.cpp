#include "kobito/animation/animator.hpp"

#include <gtest/gtest.h>

#include "kobito/config/data_dir.hpp"

namespace kobito::animation {
namespace {

TEST(CharacterAnimation, LoadsKobitosDefaultData) {
  auto a = LoadCharacterAnimation(DefaultDataDir(), "kobito");
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(a->sets.size(), 5u);
}

}  // namespace
}  // namespace kobito::animation
