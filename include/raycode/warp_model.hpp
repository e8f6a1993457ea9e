#pragma once
// A model of SIMT execution that needs no GPU (docs/warp-model.md): the per-ray sequences of
// node reads of a method (the Recording counters, traverse/recording.hpp) replayed in warps of
// 32 lanes that step in lockstep. Per method it gives the SIMD efficiency, the distinct 32-byte
// sectors a warp step touches, and for the stack traversals their stack traffic. Host only.
#include <cstdint>
#include <span>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/geom/ray.hpp"
#include "raycode/method.hpp"

namespace raycode {

inline constexpr uint32_t kWarpLanes = 32;
inline constexpr uint32_t kSectorBytes = 32;

// How rays become warps. width == 0: launch order, rays [32w, 32w + 32) form warp w (what a
// one-thread-per-ray kernel does). Otherwise the rays are a row-major image of width × height
// and each warp is a tile_w × tile_h tile of pixels (tile_w · tile_h == 32; partial tiles at
// the right and bottom edges have idle lanes).
struct WarpOrder {
  uint32_t width = 0, height = 0;
  uint32_t tile_w = 8, tile_h = 4;
};

// The sums of a replay; the ratios below are made from them, so replays add.
struct WarpTally {
  uint64_t rays = 0, warps = 0;
  uint64_t lane_steps = 0;  // node-read steps of all lanes (= the rays' node_visits)
  uint64_t warp_steps = 0;  // lockstep steps: per warp, the longest lane's step count
  uint64_t sectors = 0;     // per warp step, the distinct 32-byte sectors its lanes read; summed
  uint64_t pushes = 0, pops = 0;  // stack entries written and read (stack methods)
  uint64_t peak_depth_sum = 0;    // Σ per-ray peak stack depth (entries)
  uint32_t peak_depth_max = 0;    // the deepest any ray's stack got
  void add(const WarpTally& o);
};

struct WarpModelStats {
  WarpTally tally;
  uint32_t node_bytes = 0;          // of the method's layout (node address = base + index × this)
  uint32_t stack_entry_bytes = 0;   // 0: stackless
  uint32_t stack_entries = 0;       // the entries the kernel reserves (stack_capacity)
  double simd_efficiency() const;   // lane_steps / (32 × warp_steps); 1 when no steps
  double sectors_per_step() const;  // sectors / warp_steps
  double sectors_per_lane_step() const;  // sectors / lane_steps: 1/32 when every lane shares one
  double pushes_per_ray() const, pops_per_ray() const, mean_peak_depth() const;
  // Local memory of a thread's stack: the deepest stack reached × entry bytes, and what the
  // kernel reserves (stack_entries).
  uint64_t stack_bytes_used() const { return uint64_t(tally.peak_depth_max) * stack_entry_bytes; }
  uint64_t stack_bytes_reserved() const;
};

// The stack entry of a method's traversal in bytes (stack-dist: node and entry distance, 8;
// stack-axis/naive/random and gpu-stack-aila: a node index or child word, 4; wide4-stack and
// wide8-stack: child word and entry distance, 8); 0 for the
// stackless methods (dist-trail-short's six slots count as registers) and brute.
uint32_t stack_entry_bytes(Method m);
// The entries a method's stack holds: kMaxDepth, or kMaxDepth × (N − 1) for wideN-stack; 0 for
// the stackless methods.
uint32_t stack_capacity(Method m);

// One warp's replay. lanes[l] is lane l's sequence of node reads as Counters<Recording> keeps
// it (an entry with kFetchSameStep set joins the step before it); at most 32 lanes; node_bytes
// > 0. Warp step k runs step k of every lane that has one; its sectors are the distinct
// floor((index × node_bytes + b) / 32), b in [0, node_bytes), over those lanes' reads.
// Fills rays, warps, lane_steps, warp_steps and sectors.
WarpTally replay_warp(std::span<const std::vector<uint32_t>> lanes, uint32_t node_bytes);

// Traces every ray with the Recording counters of method m on the host (its header, so
// gpu-stack-aila too, whose lanes then vote alone: no speculation) and replays the warps of
// `order`. Throws Error for an unknown method, one the accel lacks (check_method on the GPU's
// terms) or an order whose tile is not 32 lanes or whose image is not rays.size() rays.
WarpModelStats warp_model(const Accel& accel, Method m, std::span<const Ray> rays, HitMode mode,
                          const WarpOrder& order = {}, uint32_t threads = 0);

}  // namespace raycode
