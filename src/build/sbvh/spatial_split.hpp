#pragma once
// SBVH's spatial split: the cheapest plane by the spatial bins, and performing it exactly.
#include <cstdint>

#include "build/top_down.hpp"

namespace raycode {

// The cheapest spatial split of a node: plane `bin` of `axis` at `pos`; nl / nr references and
// the binned boxes bl / br of the children. cost = C_trav·A + C_int·(A_L·N_L + A_R·N_R).
struct SpatialSplit {
  float cost = INFINITY;
  int axis = -1;
  uint32_t bin = 0;
  float pos = 0.f;
  uint32_t nl = 0, nr = 0;
  Box3f bl, br;
  bool valid() const { return axis >= 0; }
};

// Bins the node into k slabs per axis and sweeps them; only splits whose children fit the node's
// room compete (the best split that does not fit would otherwise hide one that does).
SpatialSplit find_spatial_split(const BuildContext& ctx, const BuildNode& node, uint32_t k,
                                const SahCosts& costs);

// Splits at s.pos with reference unsplitting (Stich et al. §4.4): a straddling reference goes
// whole to one side when C_1 = A(B_1 ∪ B)·N_1 + A(B_2)·(N_2 − 1) or C_2 (mirrored) beats
// C_split = A(B_1)·N_1 + A(B_2)·N_2, B_i / N_i the binned children. When the room is used up,
// straddlers are unsplit to the cheaper side. A cut reference is triangle ∩ reference box ∩
// half-space (build/sbvh/chopper.hpp), so reference boxes are exact up to a rounding margin.
// False when one side came out empty (then every reference is whole again, in the node's range).
bool perform_spatial_split(BuildContext& ctx, const BuildNode& node, const SpatialSplit& s,
                           BuildNode& lower, BuildNode& upper);

}  // namespace raycode
