#pragma once
// The pieces of the _raycode extension (one file per concept) and the one rule for errors:
// raycode::Error is RuntimeError (a limit: threads, sizes, an unavailable method) unless the call
// that raised it only checks an argument, where it is ValueError; a missing scene file is
// FileNotFoundError; std::bad_alloc is MemoryError (nanobind's own translation).
#include <nanobind/nanobind.h>

#include <shared_mutex>
#include <string>
#include <utility>

#include "raycode/core/error.hpp"
#include "raycode/method.hpp"

namespace raycode {
struct Accel;
}

namespace raycode::python {

namespace nb = nanobind;

// Lazy layouts: raycode.build makes auto's layout alone, and a method's layout is added to the
// accel on its first use (ensure_method in accel.cpp, under the unique lock of this mutex, with
// the GIL released and never taken while it is held). Every call that reads an accel's layouts
// (traces, queries, the method lists) holds the shared lock meanwhile; take it with the GIL
// released where the call may wait, and release it before taking the GIL back (the tracers do so
// per chunk), so that no thread holds it while it waits for the GIL.
std::shared_mutex& layouts_mutex(const Accel& accel);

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
