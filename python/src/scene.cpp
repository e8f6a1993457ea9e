// Scenes from Python: a spec the CLI takes (a file assimp reads, .gz, proc:NAME[:SIZE]) or the
// vertex and face arrays trimesh and Open3D hold.
#include "raycode/scene.hpp"

#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "bindings.hpp"

namespace raycode::python {
namespace {

namespace fs = std::filesystem;

using Vertices = nb::ndarray<const float, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using Faces = nb::ndarray<const int64_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;

// Whether spec is "proc:NAME:SIZE" of a known NAME and more than kMaxProceduralSize triangles:
// that is a limit (RuntimeError), every other problem of a spec a bad argument.
bool beyond_procedural_limit(const std::string& spec) {
  if (spec.rfind("proc:", 0) != 0) return false;
  const size_t colon = spec.find(':', 5);
  if (colon == std::string::npos || colon + 1 == spec.size()) return false;
  const std::vector<std::string> names = procedural_scene_names();
  if (std::find(names.begin(), names.end(), spec.substr(5, colon - 5)) == names.end()) return false;
  uint64_t v = 0;
  for (char c : spec.substr(colon + 1)) {
    if (c < '0' || c > '9') return false;
    v = std::min<uint64_t>(v * 10 + uint64_t(c - '0'), UINT64_MAX / 16);
  }
  return v > kMaxProceduralSize;
}

Scene load(const std::string& spec, const std::string& cache_dir) {
  try {
    nb::gil_scoped_release unlocked;
    return load_scene(spec, cache_dir);
  } catch (const Error& e) {
    // The loader's message, and the exception by what the file system says, not by the text.
    std::error_code ec;
    if (spec.rfind("proc:", 0) != 0 && !spec.empty() && !fs::exists(fs::path(spec), ec) && !ec) {
      // errno set, strerror and filename not: str() stays the library's message.
      nb::object err = nb::borrow(PyExc_FileNotFoundError)(e.what());
      err.attr("errno") = ENOENT;
      PyErr_SetObject(PyExc_FileNotFoundError, err.ptr());
      throw nb::python_error();
    }
    if (beyond_procedural_limit(spec)) throw;  // RuntimeError
    throw nb::value_error(e.what());
  }
}

Scene from_arrays(const Vertices& vertices, const Faces& faces, const std::string& name) {
  const size_t nv = vertices.shape(0), nf = faces.shape(0);
  const float* v = vertices.data();
  const int64_t* f = faces.data();
  if (nv > UINT32_MAX)
    throw nb::value_error(("vertices: " + std::to_string(nv) + " vertices, more than " +
                           std::to_string(UINT32_MAX) + " (faces are 32-bit indices)")
                              .c_str());
  Scene s;
  s.name = name;
  s.triangles.resize(nf);
  s.vertices.resize(nv);
  std::memcpy(s.vertices.data(), v, nv * sizeof(Vec3f));
  s.faces.resize(nf);
  for (size_t i = 0; i < nf; ++i) {
    Vec3f corner[3];
    for (int k = 0; k < 3; ++k) {
      const int64_t j = f[3 * i + k];
      if (j < 0 || uint64_t(j) >= nv)
        throw nb::value_error(("face " + std::to_string(i) + ": vertex index " + std::to_string(j) +
                               " is out of range (" + std::to_string(nv) + " vertices)")
                                  .c_str());
      corner[k] = {v[3 * j], v[3 * j + 1], v[3 * j + 2]};
      s.faces[i][k] = uint32_t(j);
    }
    s.triangles[i] = {corner[0], corner[1], corner[2]};
  }
  value_errors([&] { check_scene(s); });
  return s;
}

nb::bytes to_bytes(const Scene& s) {
  const std::string out = scene_to_bytes(s);
  return nb::bytes(out.data(), out.size());
}

Scene from_bytes(const nb::bytes& bytes) {
  const std::string_view in(static_cast<const char*>(bytes.data()), bytes.size());
  return value_errors([&] {
    nb::gil_scoped_release unlocked;
    return scene_from_bytes(in);
  });
}

nb::tuple bounds(const Scene& s) {
  const Box3f b = s.bounds();
  return nb::make_tuple(nb::make_tuple(b.lo.x, b.lo.y, b.lo.z),
                        nb::make_tuple(b.hi.x, b.hi.y, b.hi.z));
}

}  // namespace

void bind_scene(nb::module_& m) {
  static_assert(sizeof(Triangle) == 9 * sizeof(float));
  nb::class_<Scene>(m, "Scene", "A triangle array in load order (the prim id is the index).")
      .def_static(
          "load", &load, nb::arg("spec"), nb::arg("cache_dir") = "",
          "Loads a file assimp reads (optionally .gz) or makes proc:NAME[:SIZE]. A non-empty "
          "cache_dir keeps a binary copy of file scenes there. FileNotFoundError for a "
          "missing file, RuntimeError past a size limit, ValueError for every other "
          "problem.")
      .def_static("from_arrays", &from_arrays, nb::arg("vertices").noconvert(),
                  nb::arg("faces").noconvert(), nb::arg("name") = "arrays",
                  "A scene of faces (F, 3) int64 indexing vertices (V, 3) float32, both C order. "
                  "ValueError for an index out of range and for NaN, infinite or too large "
                  "vertices.")
      .def_prop_ro(
          "name", [](const Scene& s) { return s.name; }, "The spec it was loaded from.")
      .def_prop_ro("triangle_count", [](const Scene& s) { return s.triangles.size(); })
      .def_prop_ro("bounds", &bounds, "((xmin, ymin, zmin), (xmax, ymax, zmax))")
      .def_prop_ro(
          "triangles",
          [](const Scene& s) {
            return nb::ndarray<nb::numpy, const float, nb::shape<-1, 3, 3>>(
                s.triangles.data(), {s.triangles.size(), 3, 3}, nb::handle());
          },
          nb::rv_policy::reference_internal,
          "The triangles as a read-only (F, 3, 3) float32 view (triangle, corner, xyz).")
      .def_prop_ro(
          "vertices",
          [](Scene& s) {
            index_scene(s);  // a soup's mesh is welded on first use (the triangles stay)
            return nb::ndarray<nb::numpy, const float, nb::shape<-1, 3>>(
                s.vertices.data(), {s.vertices.size(), 3}, nb::handle());
          },
          nb::rv_policy::reference_internal,
          "The indexed mesh's vertices, a read-only (V, 3) float32 view: those loaded or given, "
          "or for a soup (procedural scenes) its corners welded where bit-identical.")
      .def_prop_ro(
          "faces_u32",
          [](Scene& s) {
            index_scene(s);
            return nb::ndarray<nb::numpy, const uint32_t, nb::shape<-1, 3>>(
                s.faces.data(), {s.faces.size(), 3}, nb::handle());
          },
          nb::rv_policy::reference_internal,
          "The indexed mesh's faces, a read-only (F, 3) uint32 view (raycode.Scene.faces gives "
          "int64).")
      .def("to_bytes", &to_bytes,
           "The scene as bytes (the scene cache's format, docs/formats.md): its indexed mesh, or "
           "its triangles for a soup, and its name.")
      .def_static("from_bytes", &from_bytes, nb::arg("data"),
                  "The scene of to_bytes; ValueError for bytes of another format or version, "
                  "truncated or corrupted ones.");
  m.def("procedural_scene_names", &procedural_scene_names, "NAME of every proc:NAME scene.");
  m.attr("MAX_PROCEDURAL_SIZE") = kMaxProceduralSize;
}

}  // namespace raycode::python
