// The rule of --method auto: one table, read top to bottom.
#include <fmt/format.h>

#include "raycode/core/error.hpp"
#include "raycode/trace.hpp"

namespace raycode {
namespace {

// One row: on `device`, when the wide methods' instruction set reaches `isa`, take `method`.
// Rows are read in order and the first match wins, so a faster method goes above the ones it
// beats; each device ends with a row every build matches. A new method enters the rule as one
// row here and a line of docs/methods.md backed by a study-driver run.
struct AutoRow {
  Device device;
  WideIsa isa;  // the least instruction set the row needs (Scalar: any)
  Method method;
  const char* reason;
};

constexpr AutoRow kAutoRule[] = {
    {Device::Cpu, WideIsa::Avx512, Method::Wide8Stack,
     "8-wide nodes, the AVX2 row's method: AVX-512 runs the same node test in wider "
     "registers (not yet timed on an AVX-512 machine)"},
    {Device::Cpu, WideIsa::Avx2, Method::Wide8Stack,
     "8-wide nodes tested in one AVX2 instruction stream: the fastest CPU method on AVX2 "
     "(bench/results/embree-20261218)"},
    {Device::Cpu, WideIsa::Scalar, Method::Wide8Stack,
     "without SIMD, 8-wide nodes still visit fewer nodes than the binary stack and were never "
     "slower than stack-dist in the study (bench/results/auto-rule-20261218)"},
    {Device::Cpu, WideIsa::Scalar, Method::StackDist,
     "the standard layout, for an accel made without the wide layouts"},
    {Device::Gpu, WideIsa::Scalar, Method::GpuStackAila,
     "the while-while kernel of Aila & Laine (HPG 2009), designed for SIMT warps (no device "
     "run has timed the kernels against each other yet)"},
};

// Whether the instruction set `have` reaches `need` (Scalar < Avx2 < Avx512).
bool reaches(WideIsa have, WideIsa need) { return uint32_t(have) >= uint32_t(need); }

WideIsa resolved(WideIsa isa) { return isa == WideIsa::Auto ? best_wide_isa() : isa; }

}  // namespace

MethodChoice choose_method(WideIsa isa, Device device) {
  const WideIsa have = resolved(isa);
  for (const AutoRow& r : kAutoRule)
    if (r.device == device && reaches(have, r.isa)) return {r.method, r.reason};
  throw Error("method auto: no rule for this device");  // unreachable: each device ends with Scalar
}

MethodChoice choose_method(const Accel& accel, WideIsa isa, Device device) {
  const WideIsa have = resolved(isa);
  for (const AutoRow& r : kAutoRule) {
    if (r.device != device || !reaches(have, r.isa)) continue;
    try {
      check_method(accel, r.method, device);
      return {r.method, r.reason};
    } catch (const Error&) {
      // the accel lacks this row's layout: the next row
    }
  }
  throw Error(fmt::format("method auto: the accel holds the layout of none of auto's methods "
                          "for the {}", device == Device::Gpu ? "GPU" : "CPU"));
}

Method parse_method_or_auto(std::string_view id, WideIsa isa, Device device) {
  return id == kAutoMethodId ? choose_method(isa, device).method : parse_method(id);
}

}  // namespace raycode
