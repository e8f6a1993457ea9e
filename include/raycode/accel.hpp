#pragma once
// A scene's BVH: the build tree and the traversal layouts made from it (every layout, or those
// of the methods asked for). Host only.
#include <cstdint>
#include <string>
#include <vector>

#include "raycode/core/node_array.hpp"

#include "raycode/build/median.hpp"
#include "raycode/build/sah.hpp"
#include "raycode/build/sbvh.hpp"
#include "raycode/geom/triangle.hpp"
#include "raycode/layout/aila_node.hpp"
#include "raycode/layout/binary_tree.hpp"
#include "raycode/layout/bvh32.hpp"
#include "raycode/layout/raycode_node.hpp"
#include "raycode/layout/raycode_sib_node.hpp"
#include "raycode/layout/skip_node.hpp"
#include "raycode/layout/wide_node.hpp"
#include "raycode/method.hpp"
#include "raycode/scene.hpp"

namespace raycode {

struct BuildOptions {
  SahConfig sah{};
  MedianConfig median{};
  SbvhConfig sbvh{};
  bool with_epo = false;  // EPO costs a second pass over the tree; off by default
  // The methods the accel must serve: build_accel makes the layouts they traverse (layout_of)
  // and no other, and keeps the load-order triangles only for brute. Every method by default.
  // oracle_counts and the secondary kinds of generate_rays trace the standard layout: include
  // stack-dist for them. The accel is complete when build_accel returns (nothing is built
  // later), so it can be traced from many threads at once.
  std::vector<Method> methods = all_methods();
};

struct Accel {
  Builder builder = Builder::Sah;
  uint32_t triangle_count = 0;
  BinaryTree tree;
  TreeStats stats;
  std::vector<Triangle> triangles;  // the scene's triangles, load order (brute; else empty)
  std::vector<Triangle> ref_tris;   // the triangle of each reference, in refs order
  std::vector<uint32_t> ref_prims;  // the prim id of each reference
  NodeArray<Bvh32Node> bvh32;     // stack-* methods
  NodeArray<SkipNode> skip_fixed, skip_random;        // skip-fixed, skip-random
  NodeArray<RayCodeNode> raycode_axis, raycode_geo;   // raycode-axis (and hapala), raycode-geo
  NodeArray<RayCodeSibNode> raycode_sib;              // raycode-sib; empty past its limits:
  std::string raycode_sib_unavailable;                // then why (check_method reports it)
  NodeArray<AilaNode> aila;                           // gpu-stack-aila; empty past its limits:
  std::string aila_unavailable;                       // then why
  NodeArray<WideNode4> wide4;                         // wide4-*
  NodeArray<WideNode8> wide8;                         // wide8-*
  NodeArray<WideTriangles4> wide_blocks;              // the leaves of both; empty past their
  std::string wide_unavailable;                       // limits: then why
  double wide_ms = 0;  // making the leaf blocks and the wide layouts asked for (the collapse)

  Bvh32View bvh32_view() const { return {bvh32.data(), static_cast<uint32_t>(bvh32.size())}; }
  static SkipView view(const NodeArray<SkipNode>& v) {
    return {v.data(), static_cast<uint32_t>(v.size())};
  }
  static RayCodeView view(const NodeArray<RayCodeNode>& v) {
    return {v.data(), static_cast<uint32_t>(v.size())};
  }
  static RayCodeSibView view(const NodeArray<RayCodeSibNode>& v) {
    return {v.data(), static_cast<uint32_t>(v.size())};
  }
  static AilaView view(const NodeArray<AilaNode>& v) {
    return {v.data(), static_cast<uint32_t>(v.size())};
  }
  // Nodes and bytes of the node layout a method traverses (layout_of(m); not counting
  // triangles; node_bytes(layout_of(m)) each). Throws Error for an unknown method.
  uint64_t layout_nodes(Method m) const;
  uint64_t layout_bytes(Method m) const;
  // Bytes of the triangle data method m reads: the load-order triangles for brute, the leaf blocks
  // for the wide methods, the per-reference triangles and prim ids for the others.
  uint64_t triangle_bytes(Method m) const;
};

Accel build_accel(const Scene& scene, Builder builder, const BuildOptions& options = {});

// Bytes of one node of layout l: 64 for Aila64, 128 for Wide4, 256 for Wide8, 32 for the others
// (0 for Layout::None).
uint32_t node_bytes(Layout l);

// What trace() and gpu_trace() check before anything else, so that both devices fail alike
// (each names its device: a GpuOnly method on Device::Cpu is Error "method 'gpu-stack-aila' runs
// on the GPU only (--device gpu)", before any other check but the unknown value):
// throws Error for a value outside the method table (throw_unknown_method) and for a method
// whose layout the accel lacks while its tree is not empty ("method 'skip-fixed' is
// unavailable: the accel has no skip-fixed layout", e.g. one not among BuildOptions::methods),
// for brute on an accel without its load-order triangles, and for every method but brute on a tree
// of more than kMaxDepth (64) levels by stats.depth.
// raycode-sib on an accel whose tree is past that layout's limits names the limit
// (raycode_sib_unavailable): "method 'raycode-sib' is unavailable: 9000000 references exceed its
// limit of 8388608 (23-bit first reference)".
// The same holds for gpu-stack-aila past its limits (aila_unavailable) and the wide methods past
// theirs (wide_unavailable).
void check_method(const Accel& accel, Method m, Device device = Device::Cpu);

// Convert a build tree to the 32-byte standard layout (children adjacent: the converter
// places them so); throws Error on a malformed tree.
NodeArray<Bvh32Node> make_bvh32(const BinaryTree& tree);
// Checks a Bvh32 layout (indices in range, each node reached once, boxes nested); throws Error.
void validate(const NodeArray<Bvh32Node>& nodes, uint32_t ref_count);

}  // namespace raycode
