// TEMPORARY placeholder until the stackless layouts land.
#include "raycode/accel.hpp"

namespace raycode {
void make_stackless_layouts(Accel&) {}
uint64_t stackless_layout_nodes(const Accel& a, Method) { return 0; }
}  // namespace raycode
