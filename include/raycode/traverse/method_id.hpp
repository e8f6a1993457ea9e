#pragma once
// The traversal methods (DESIGN §2); their stable string ids are in raycode/method.hpp.
// Plain enum, no std: the CUDA kernels dispatch on it.

namespace raycode {

enum class Method {
  Brute,        // "brute": every triangle; the reference for tests
  StackDist,    // "stack-dist": child boxes at the parent, nearer child first
  StackAxis,    // "stack-axis": own box, children by direction sign along the split axis (pbrt)
  StackNaive,   // "stack-naive": own box, children pushed in fixed order (seed §1.3)
  StackRandom,  // "stack-random": own box, random order per push (seed §1.3)
  SkipFixed,    // "skip-fixed": threaded layout, negative side first (Thrane & Simonsen)
  SkipRandom,   // "skip-random": threaded layout, children shuffled at build time
  RaycodeAxis,  // "raycode-axis": ray-code node, mask from the split axis (seed §1.4–1.5)
  RaycodeGeo,   // "raycode-geo": ray-code node, mask from child centroids
  Hapala,       // "hapala": parent pointers, three-state automaton (Hapala et al. 2011)
};

}  // namespace raycode
