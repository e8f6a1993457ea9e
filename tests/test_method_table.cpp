// The columns of RAYCODE_METHODS agree with each other, with the layouts and with the
// traversal headers they are read from.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "raycode/accel.hpp"
#include "raycode/core/error.hpp"
#include "raycode/method.hpp"

namespace raycode {
namespace {

const std::set<std::string> kFamilies = {"reference", "stack", "naive",    "skip",
                                         "raycode",   "trail", "automaton"};
const std::set<std::string> kOrders = {"none", "distance", "axis", "geometry", "fixed", "random"};
const std::set<std::string> kStates = {"none",  "stack",        "short-stack",
                                       "trail", "parent-links", "skip-links"};

TEST(MethodTable, EveryMethodHasItsColumnsInTheVocabulary) {
  for (Method m : all_methods()) {
    const MethodInfo i = method_info(m);
    const std::string ctx(i.id);
    EXPECT_EQ(i.id, method_id(m));
    EXPECT_TRUE(kFamilies.count(std::string(i.family))) << ctx << " " << i.family;
    EXPECT_TRUE(kOrders.count(std::string(i.order))) << ctx << " " << i.order;
    EXPECT_TRUE(kStates.count(std::string(i.state))) << ctx << " " << i.state;
    EXPECT_TRUE(i.runs == "both" || i.runs == "gpu-only") << ctx;
    EXPECT_EQ(i.runs == "both", runs_on(m, Device::Cpu)) << ctx;
    EXPECT_EQ(i.layout, layout_id(layout_of(m))) << ctx;
    EXPECT_EQ(i.family, method_family(m)) << ctx;
  }
}

TEST(MethodTable, WidthMatchesTheLayoutNode) {
  for (Method m : all_methods()) {
    const MethodInfo i = method_info(m);
    const Layout l = layout_of(m);
    if (l == Layout::None) {
      EXPECT_EQ(i.width, 0u) << i.id;
      continue;
    }
    // The binary layouts' nodes are 32 bytes (64 for Aila's, both boxes in the parent); a wide
    // node holds N children of 32 bytes each.
    EXPECT_TRUE(i.width == 2 || i.width == 4 || i.width == 8) << i.id;
    if (i.width > 2) {
      EXPECT_EQ(node_bytes(l), 32u * i.width) << i.id;
    } else {
      EXPECT_TRUE(node_bytes(l) == 32u || node_bytes(l) == 64u) << i.id;
    }
    EXPECT_EQ(wide_width(m), i.width > 2 ? i.width : 0u) << i.id;
  }
  EXPECT_EQ(method_info(Method::Wide4Stack).width, 4u);
  EXPECT_EQ(method_info(Method::Wide8Raycode).width, 8u);
  EXPECT_EQ(method_info(Method::StackDist).width, 2u);
}

TEST(MethodTable, StackMethodsAreNotStackless) {
  for (Method m : all_methods()) {
    const MethodInfo i = method_info(m);
    EXPECT_EQ(i.stackless, i.state != "stack" && i.state != "none") << i.id;
    // A full stack holds an entry per level at least; a stackless state is a few registers.
    if (i.state == "stack") {
      EXPECT_GE(i.state_bytes, kMaxDepth * sizeof(uint32_t)) << i.id;
    }
    if (i.stackless) {
      EXPECT_LT(i.state_bytes, kStackOwnBoxStateBytes) << i.id;
    }
  }
  const MethodInfo brute = method_info(Method::Brute);
  EXPECT_FALSE(brute.stackless);
  EXPECT_EQ(brute.family, "reference");
  EXPECT_EQ(brute.order, "none");
  EXPECT_EQ(brute.state, "none");
  EXPECT_EQ(brute.state_bytes, 0u);
  EXPECT_TRUE(method_info(Method::DistTrailShort).stackless);
  EXPECT_EQ(method_info(Method::DistTrailShort).state, "short-stack");
}

// The figures of docs/methods.md, each derived from its traversal header's declarations.
TEST(MethodTable, StateBytesAsDocumented) {
  const std::pair<Method, uint32_t> expect[] = {
      {Method::Brute, 0},         {Method::StackDist, 516},     {Method::StackAxis, 260},
      {Method::StackNaive, 260},  {Method::StackRandom, 268},   {Method::SkipFixed, 0},
      {Method::SkipRandom, 0},    {Method::RaycodeAxis, 0},     {Method::RaycodeGeo, 0},
      {Method::Hapala, 8},        {Method::RaycodeSib, 0},      {Method::RaycodeTrail, 12},
      {Method::DistTrail, 20},    {Method::DistTrailShort, 68}, {Method::GpuStackAila, 264},
      {Method::Wide4Stack, 1540}, {Method::Wide8Stack, 3588},   {Method::Wide4Raycode, 98},
      {Method::Wide8Raycode, 114}};
  ASSERT_EQ(std::size(expect), kMethodCount);
  for (const auto& [m, bytes] : expect)
    EXPECT_EQ(method_info(m).state_bytes, bytes) << method_id(m);
}

TEST(MethodTable, FamiliesOfTheContract) {
  EXPECT_EQ(method_family(Method::GpuStackAila), "stack");
  EXPECT_EQ(method_family(Method::Wide8Stack), "stack");
  EXPECT_EQ(method_family(Method::Wide4Raycode), "raycode");
  EXPECT_EQ(method_family(Method::StackRandom), "naive");
  EXPECT_EQ(method_family(Method::Hapala), "automaton");
  EXPECT_EQ(method_family(Method::DistTrailShort), "trail");
  EXPECT_EQ(method_info(Method::RaycodeGeo).order, "geometry");
  EXPECT_EQ(method_info(Method::SkipRandom).state, "skip-links");
  EXPECT_EQ(method_info(Method::GpuStackAila).runs, "gpu-only");
}

TEST(MethodTable, UnknownValueIsTheOneError) {
  const Method bad = static_cast<Method>(kMethodCount);
  try {
    (void)method_info(bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "unknown method " + std::to_string(kMethodCount) +
                                         " (valid: 0.." + std::to_string(kMethodCount - 1) + ")");
  }
  EXPECT_THROW((void)method_family(bad), Error);
}

}  // namespace
}  // namespace raycode
