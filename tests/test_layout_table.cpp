// The layout table (layout/layout_id.hpp, layouts.hpp, layout_table.hpp): each row's traits,
// and an accel holding the layouts generically.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "raycode/accel.hpp"
#include "raycode/core/error.hpp"
#include "raycode/method.hpp"
#include "raycode/scene.hpp"

namespace raycode {
namespace {

TEST(LayoutTable, RowsHaveIdsNodesAndTheirFromFirst) {
  std::set<std::string> ids;
  for_each_layout([&](auto tag) {
    constexpr Layout l = decltype(tag)::value;
    ids.insert(std::string(layout_id(l)));
    EXPECT_EQ(node_bytes(l), sizeof(LayoutNode<l>)) << layout_id(l);
    EXPECT_LT(uint32_t(layout_from(l)), uint32_t(l)) << layout_id(l);
  });
  EXPECT_EQ(ids.size(), kLayoutCount - 1);  // unique, None not a row
  EXPECT_EQ(layout_id(Layout::None), "none");
  EXPECT_EQ(layout_id(Layout::Aila64), "aila64");
  EXPECT_EQ(layout_id(Layout(kLayoutCount)), "?");
  EXPECT_EQ(node_bytes(Layout::None), 0u);
  EXPECT_EQ(node_bytes(Layout::Bvh32), 32u);
  EXPECT_EQ(node_bytes(Layout::Aila64), 64u);
  EXPECT_EQ(node_bytes(Layout::Wide4), 128u);
  EXPECT_EQ(node_bytes(Layout::Wide8), 256u);
  EXPECT_EQ(layout_from(Layout::Wide8), Layout::WideBlocks);
}

TEST(LayoutTable, EveryMethodTraversesARowOrNone) {
  for (Method m : all_methods()) {
    const Layout l = layout_of(m);
    EXPECT_EQ(l == Layout::None, m == Method::Brute) << method_id(m);
    EXPECT_NE(layout_id(l), "?") << method_id(m);
  }
}

TEST(LayoutTable, OnlyTheLayoutsAskedForAndTheirFromAreMade) {
  const Scene scene = make_procedural_scene("soup", 500);
  BuildOptions o;
  o.methods = {Method::Wide4Raycode, Method::SkipRandom};
  const Accel a = build_accel(scene, Builder::Sah, o);
  for_each_layout([&](auto tag) {
    constexpr Layout l = decltype(tag)::value;
    const bool made = l == Layout::Wide4 || l == Layout::WideBlocks || l == Layout::SkipRandom;
    EXPECT_EQ(!a.nodes<l>().empty(), made) << layout_id(l);
    EXPECT_TRUE(a.layouts[l].unavailable.empty()) << layout_id(l);
  });
  EXPECT_EQ(a.layout_bytes(Method::Wide4Stack), a.nodes<Layout::Wide4>().size() * 128u);
  EXPECT_EQ(a.triangle_bytes(Method::Wide4Stack),
            a.nodes<Layout::WideBlocks>().size() * sizeof(WideTriangles4));
  // The typed views read the same arrays.
  const WideView<4> w = a.view<Layout::Wide4>();
  EXPECT_EQ(w.nodes, a.nodes<Layout::Wide4>().data());
  EXPECT_EQ(w.blocks, a.nodes<Layout::WideBlocks>().data());
  EXPECT_EQ(w.block_count, a.nodes<Layout::WideBlocks>().size());
  EXPECT_EQ(Accel::view(a.nodes<Layout::SkipRandom>()).node_count,
            a.nodes<Layout::SkipRandom>().size());
  try {
    check_method(a, Method::Wide8Stack);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "method 'wide8-stack' is unavailable: the accel was built without it; build with "
              "'wide8-stack' among the methods (BuildOptions::methods, "
              "raycode.build(..., methods=[...])) or add it (add_layouts)");
  }
}

// Every layout past its limits is reported alike: "method 'X' is unavailable: <reason>", and the
// layouts made from it inherit the reason.
TEST(LayoutTable, UnavailableIsReportedAlikeForEveryLayout) {
  const Scene scene = make_procedural_scene("soup", 200);
  for_each_layout([&](auto tag) {
    constexpr Layout l = decltype(tag)::value;
    Accel a = build_accel(scene, Builder::Sah);
    a.nodes<l>().clear();
    a.layouts[l].unavailable = "past a limit";
    for (Method m : all_methods()) {
      if (layout_of(m) != l) continue;
      try {
        check_method(a, m, Device::Gpu);
        ADD_FAILURE() << method_id(m);
      } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "method '" + std::string(method_id(m)) + "' is unavailable: past a limit");
      }
    }
  });
}

}  // namespace
}  // namespace raycode
