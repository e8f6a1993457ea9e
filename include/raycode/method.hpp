#pragma once
// The traversal methods and their stable ids (DESIGN §2). Host only.
#include <string>
#include <string_view>
#include <vector>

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

std::string_view method_id(Method m);
// Throws raycode::Error naming the valid ids when the id is unknown.
Method parse_method(std::string_view id);
// Every method, brute first.
std::vector<Method> all_methods();
// "all" → every method; otherwise a comma-separated list of ids.
std::vector<Method> parse_method_list(std::string_view list);

enum class Builder { Sah, Median, Sbvh };
std::string_view builder_id(Builder b);  // "sah", "median", "sbvh"
Builder parse_builder(std::string_view id);

enum class HitMode { Closest, Any };
std::string_view hit_mode_id(HitMode m);  // "closest", "any"
HitMode parse_hit_mode(std::string_view id);

}  // namespace raycode
