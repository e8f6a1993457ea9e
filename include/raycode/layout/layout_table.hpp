#pragma once
// Every layout's host side, so that each row of RAYCODE_LAYOUTS (layout_id.hpp) has its
// LayoutBuild here, and what an accel does with any of them: keep it type-erased
// (LayoutStore), make it on demand (build_layout), read its nodes back typed (stored_nodes).
// A new layout's header is included here. Host only.
#include <any>
#include <array>
#include <chrono>
#include <cstdint>
#include <string>

#include "raycode/layout/aila_layout.hpp"
#include "raycode/layout/bvh32_layout.hpp"
#include "raycode/layout/layout_build.hpp"
#include "raycode/layout/layout_id.hpp"
#include "raycode/layout/layouts.hpp"
#include "raycode/layout/raycode_layout.hpp"
#include "raycode/layout/raycode_sib_layout.hpp"
#include "raycode/layout/skip_layout.hpp"
#include "raycode/layout/wide_layout.hpp"

namespace raycode {

template <Layout L>
using LayoutStored = typename LayoutBuild<L>::Stored;

// One layout of an accel: LayoutBuild<l>::Stored (its node array, by default) when it was made,
// nothing when it was not asked for; why it was left out when it is past its limits.
struct LayoutStore {
  std::any stored;
  std::string unavailable;  // empty unless the layout is past its limits (or those of its From)
  double build_ms = 0;      // making and checking it
};

// One LayoutStore per Layout (Layout::None's stays empty).
struct LayoutStores {
  std::array<LayoutStore, kLayoutCount> of;
  LayoutStore& operator[](Layout l) { return of[uint32_t(l)]; }
  const LayoutStore& operator[](Layout l) const { return of[uint32_t(l)]; }
};

// Calls f(LayoutTag<L>{}) for every row of the table, in its order.
template <class F>
constexpr void for_each_layout(F&& f) {
#define RAYCODE_LAYOUT_VISIT(name, id, from) f(LayoutTag<Layout::name>{});
  RAYCODE_LAYOUTS(RAYCODE_LAYOUT_VISIT)
#undef RAYCODE_LAYOUT_VISIT
}

// The nodes of layout L kept in s; an empty array when it holds none.
template <Layout L>
const NodeArray<LayoutNode<L>>& stored_nodes(const LayoutStore& s) {
  static const NodeArray<LayoutNode<L>> none;
  const LayoutStored<L>* p = std::any_cast<LayoutStored<L>>(&s.stored);
  return p ? LayoutBuild<L>::nodes(*p) : none;
}
// The same, to be written (an empty array is put in s first when it holds none).
template <Layout L>
NodeArray<LayoutNode<L>>& stored_nodes(LayoutStore& s) {
  if (!std::any_cast<LayoutStored<L>>(&s.stored)) s.stored = LayoutStored<L>{};
  return LayoutBuild<L>::nodes(*std::any_cast<LayoutStored<L>>(&s.stored));
}

// The number of nodes of layout l in stores (0 for Layout::None and one not made).
inline uint64_t stored_count(const LayoutStores& stores, Layout l) {
  uint64_t n = 0;
  for_each_layout([&](auto tag) {
    if (decltype(tag)::value == l) n = stored_nodes<decltype(tag)::value>(stores[l]).size();
  });
  return n;
}

// Makes layout L from in into stores[L] and checks it (its From, already made, with it). Past
// its limits, or its From's, it is left empty with the reason in `unavailable`.
template <Layout L>
void build_layout(LayoutStores& stores, const LayoutInput& in) {
  using Build = LayoutBuild<L>;
  constexpr Layout from = layout_from(L);
  LayoutStore& s = stores[L];
  const auto t0 = std::chrono::steady_clock::now();
  if constexpr (from == Layout::None) {
    s.stored = Build::build(in, &s.unavailable);
    if (s.unavailable.empty()) Build::validate(*std::any_cast<LayoutStored<L>>(&s.stored), in);
  } else {
    const LayoutStore& f = stores[from];
    const LayoutStored<from>* made = std::any_cast<LayoutStored<from>>(&f.stored);
    if (!f.unavailable.empty() || !made) {
      s.unavailable = f.unavailable.empty()
                          ? "its " + std::string(layout_name(from)) + " layout was not made"
                          : f.unavailable;
    } else {
      s.stored = Build::build(in, *made);
      Build::validate(*std::any_cast<LayoutStored<L>>(&s.stored), in, *made);
    }
  }
  s.build_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Runs LayoutBuild<L>::finish on stores[L] where L has one and was made.
template <Layout L>
void finish_layout(LayoutStores& stores) {
  if constexpr (requires(LayoutStored<L>& s) { LayoutBuild<L>::finish(s); }) {
    if (auto* p = std::any_cast<LayoutStored<L>>(&stores[L].stored)) LayoutBuild<L>::finish(*p);
  }
}

}  // namespace raycode
