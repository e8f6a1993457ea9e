// The _raycode extension: the library's scenes, accels, tracer and ray generators on numpy
// arrays. raycode/__init__.py wraps it (dtype and layout conversion, dict results, Open3D's
// calls); docs/python.md is its manual.
#include "bindings.hpp"

NB_MODULE(_raycode, m) {
  m.doc() =
      "raycode's C++ core: scenes, BVH builds, batch tracing and ray generation. Use the "
      "`raycode` package, which converts arrays and shapes results, rather than this module.";
  raycode::python::bind_scene(m);
  raycode::python::bind_accel(m);
  raycode::python::bind_raygen(m);
  raycode::python::bind_query(m);
}
