#pragma once
// The pieces of the _raycode extension (one file per concept) and the one rule for errors:
// raycode::Error is RuntimeError (a limit: threads, sizes, an unavailable method) unless the call
// that raised it only checks an argument, where it is ValueError; a missing scene file is
// FileNotFoundError; std::bad_alloc is MemoryError (nanobind's own translation).
#include <nanobind/nanobind.h>

#include <string>
#include <utility>

#include "raycode/core/error.hpp"
#include "raycode/method.hpp"

namespace raycode::python {

namespace nb = nanobind;

void bind_scene(nb::module_& m);
void bind_accel(nb::module_& m);
void bind_raygen(nb::module_& m);
void bind_query(nb::module_& m);

// A method id as the module's calls take it (not "auto"), else ValueError listing the ids
// valid there: with traced, "auto" and the methods the CPU tracer runs (a GPU-only id is
// refused); else every id of the method table (method_info, layout sizes).
Method parse_python_method(const std::string& id, bool traced = true);

// Runs f, whose every raycode::Error means that an argument was bad: ValueError.
template <class F>
decltype(auto) value_errors(F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const Error& e) {
    throw nb::value_error(e.what());
  }
}

}  // namespace raycode::python
