// Built-in procedural scenes, so every command runs without files. Deterministic: one
// integer RNG (splitmix64) and plain arithmetic; no std:: distributions (their output is
// implementation-defined). The SIZE of each scene is its approximate triangle budget.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "raycode/core/error.hpp"
#include "raycode/core/rng.hpp"
#include "raycode/scene.hpp"

// The same scene from every build: no fused multiply-add contraction here, whatever -march
// allows (with -march=native GCC would otherwise fuse and change vertex bits).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

namespace raycode {
namespace {

constexpr double kPi = std::numbers::pi;

// The splitmix64 stream of core/rng.hpp, with the interval form defined here, after the
// fp-contract pragma, so that a + (b - a)·u is never fused.
struct Rng : SplitMix64 {
  using SplitMix64::SplitMix64;
  using SplitMix64::uniform;
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
};


int cells(double length, double h) { return std::max(1, int(std::ceil(length / h - 1e-9))); }

// Emits triangles, or only counts them (count_only) so that a generator can search the
// tessellation detail that meets a triangle budget without building anything.
struct Mesh {
  bool count_only = false;
  uint64_t count = 0;
  std::vector<Triangle> tris;

  void tri(Vec3d a, Vec3d b, Vec3d c) {
    ++count;
    if (!count_only) tris.push_back({to_float(a), to_float(b), to_float(c)});
  }
  void quad(Vec3d a, Vec3d b, Vec3d c, Vec3d d) {
    tri(a, b, c);
    tri(a, c, d);
  }
  // The parallelogram o + s·u + t·v, s, t in [0, 1], as nu × nv cells of two triangles.
  // Shared grid lines are computed by one formula, so the grid is watertight.
  void grid(Vec3d o, Vec3d u, Vec3d v, int nu, int nv) {
    if (count_only) {
      count += 2ull * uint64_t(nu) * uint64_t(nv);
      return;
    }
    auto p = [&](int i, int j) { return o + u * (double(i) / nu) + v * (double(j) / nv); };
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) quad(p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
  }
  // Horizontal rectangle [x0,x1] × [z0,z1] at height y with cells of about h.
  void floor_rect(double x0, double x1, double z0, double z1, double y, double h) {
    if (x1 <= x0 || z1 <= z0) return;
    grid({x0, y, z0}, {x1 - x0, 0, 0}, {0, 0, z1 - z0}, cells(x1 - x0, h), cells(z1 - z0, h));
  }
  // The outer rectangle minus the inner one (a gallery floor, a roof with an opening).
  void floor_ring(double X0, double X1, double Z0, double Z1, double x0, double x1, double z0, double z1,
                  double y, double h) {
    floor_rect(X0, X1, Z0, z0, y, h);
    floor_rect(X0, X1, z1, Z1, y, h);
    floor_rect(X0, x0, z0, z1, y, h);
    floor_rect(x1, X1, z0, z1, y, h);
  }
  // A surface of revolution about the vertical axis through (cx, cz): rings (radius, height)
  // joined by n-sided bands; a fan closes the bottom when cap_bottom, the top when cap_top.
  void lathe(double cx, double cz, const std::vector<std::pair<double, double>>& rings, int n, double phase,
             bool cap_bottom, bool cap_top) {
    const int nr = int(rings.size());
    if (count_only) {
      count += uint64_t(nr - 1) * 2ull * uint64_t(n) + (cap_bottom ? n : 0) + (cap_top ? n : 0);
      return;
    }
    auto p = [&](int ring, int k) {
      const double a = phase + 2.0 * kPi * double(k % n) / n;  // k = n closes the ring exactly
      const double r = rings[ring].first;
      return Vec3d{cx + r * std::cos(a), rings[ring].second, cz + r * std::sin(a)};
    };
    for (int j = 0; j + 1 < nr; ++j)
      for (int k = 0; k < n; ++k) quad(p(j, k), p(j, k + 1), p(j + 1, k + 1), p(j + 1, k));
    if (cap_bottom)
      for (int k = 0; k < n; ++k) tri({cx, rings[0].second, cz}, p(0, k + 1), p(0, k));
    if (cap_top)
      for (int k = 0; k < n; ++k) tri({cx, rings[nr - 1].second, cz}, p(nr - 1, k), p(nr - 1, k + 1));
  }
};

// Finds the detail level whose triangle count is closest to the budget: count(detail) does
// not decrease with detail, so bisection on the counting pass works.
template <class Build>
double detail_for_budget(uint64_t budget, Build build) {
  auto count = [&](double d) {
    Mesh m;
    m.count_only = true;
    build(m, d);
    return m.count;
  };
  double lo = 0.01, hi = 1.0;
  if (count(lo) >= budget) return lo;
  while (count(hi) < budget && hi < 1e5) hi *= 2;
  for (int it = 0; it < 48; ++it) {
    const double mid = 0.5 * (lo + hi);
    (count(mid) < budget ? lo : hi) = mid;
  }
  const double clo = double(count(lo)), chi = double(count(hi));
  return (double(budget) - clo <= chi - double(budget)) ? lo : hi;
}

// ---- atrium ----------------------------------------------------------------------------
//
// A Sponza-like interior, metres, y up: a building 36 × 16 (x × z) and 16 high around an
// open courtyard of 30 × 10 (x ∈ [-15, 15], z ∈ [-5, 5]). Around the courtyard run two
// storeys of arcades (arcade walls 0.6 thick centred on x = ±15 and z = ±5): polygonal
// columns with base, capital and abacus, and a semicircular arch (a tessellated half ring)
// in every bay; 10 bays on each long side, 3 on each short side. The ground gallery is
// covered by the upper gallery floor (slab 7.5–7.8), the upper gallery by the roof at
// y = 16, which has a rectangular opening (x ∈ [-14.7, 14.7], z ∈ [-4.7, 4.7]) over the
// whole courtyard. The bounding box is [-18, 18] × [0, 16] × [-8, 8]; its centre
// (0, 8, 0) is in the open courtyard, in free space, and straight above it is the opening,
// so "inside" rays from the centre start in empty space and some of them escape to the sky.
// A few vases (dense small triangles, like Sponza's ornaments) stand in the courtyard.

struct WallFrame {  // a point (s along the wall, y up, w across it)
  Vec3d o, e, n;
  Vec3d at(double s, double y, double w) const { return o + e * s + Vec3d{0, y, 0} + n * w; }
};

// One bay of an arcade wall: the rectangle s ∈ [sa, sb], y ∈ [ys, yt] minus the half disc of
// radius ri about (sc, ys), on both faces of a wall of thickness t, plus the intrados (the
// underside of the arch). The panel is cut into strips radiating from the disc centre: one
// per angle sample (the rectangle's top corners are samples too), each cut into rows.
void arch_bay(Mesh& m, const WallFrame& f, double sa, double sb, double sc, double ys, double yt, double ri,
              double t, int samples, double h, bool cap_a, bool cap_b) {
  std::vector<double> ang;
  const double ca = std::atan2(yt - ys, sa - sc), cb = std::atan2(yt - ys, sb - sc);
  const double step = kPi / samples;
  for (int i = 0; i <= samples; ++i) {
    const double a = kPi - step * i;
    if (std::abs(a - ca) > 0.25 * step && std::abs(a - cb) > 0.25 * step) ang.push_back(a);
  }
  ang.push_back(ca);
  ang.push_back(cb);
  std::sort(ang.begin(), ang.end(), std::greater<>());
  const int na = int(ang.size());
  // Inner point (on the arch) and outer point (on the rectangle) of every sample.
  std::vector<std::pair<double, double>> in(na), out(na);
  double longest = 0;
  for (int i = 0; i < na; ++i) {
    const double a = ang[i];
    double c = std::cos(a), s = std::sin(a);
    if (i == 0) c = -1, s = 0;  // exact springing points
    if (i == na - 1) c = 1, s = 0;
    in[i] = {sc + ri * c, ys + ri * s};
    double tt = 1e300;
    if (s > 0) tt = (yt - ys) / s;
    if (c > 0) tt = std::min(tt, (sb - sc) / c);
    if (c < 0) tt = std::min(tt, (sa - sc) / c);
    out[i] = {sc + tt * c, ys + tt * s};
    if (i == 0) out[i] = {sa, ys};
    if (i == na - 1) out[i] = {sb, ys};
    longest = std::max(longest, std::hypot(out[i].first - in[i].first, out[i].second - in[i].second));
  }
  const int rows = cells(longest, h);
  const int across = cells(t, h);
  if (m.count_only) {
    m.count += 2ull * 2 * uint64_t(na - 1) * rows + 2ull * uint64_t(na - 1) * across;
    if (cap_a) m.count += 2ull * across * cells(yt - ys, h);
    if (cap_b) m.count += 2ull * across * cells(yt - ys, h);
    return;
  }
  auto panel = [&](int i, int j, double w) {
    const double u = double(j) / rows;
    return f.at(in[i].first + (out[i].first - in[i].first) * u, in[i].second + (out[i].second - in[i].second) * u,
                w);
  };
  for (double w : {-0.5 * t, 0.5 * t})
    for (int i = 0; i + 1 < na; ++i)
      for (int j = 0; j < rows; ++j) m.quad(panel(i, j, w), panel(i + 1, j, w), panel(i + 1, j + 1, w), panel(i, j + 1, w));
  for (int i = 0; i + 1 < na; ++i)
    for (int k = 0; k < across; ++k) {
      const double w0 = -0.5 * t + t * k / across, w1 = -0.5 * t + t * (k + 1) / across;
      m.quad(f.at(in[i].first, in[i].second, w0), f.at(in[i + 1].first, in[i + 1].second, w0),
             f.at(in[i + 1].first, in[i + 1].second, w1), f.at(in[i].first, in[i].second, w1));
    }
  const int up = cells(yt - ys, h);
  if (cap_a) m.grid(f.at(sa, ys, -0.5 * t), f.n * t, Vec3d{0, yt - ys, 0}, across, up);
  if (cap_b) m.grid(f.at(sb, ys, -0.5 * t), f.n * t, Vec3d{0, yt - ys, 0}, across, up);
}

void build_atrium(Mesh& m, double d) {
  const double h = 0.8 / d;                                   // cell size of flat surfaces
  const int sides = 4 * std::max(1, int(std::lround(3.4 * d)));  // column sides: 16 at the default
  const int arch_samples = std::max(3, int(std::lround(20 * d)));
  const double hv = 0.5 / d;                                  // vertical cell of column shafts
  const bool ornate = d >= 0.3;                               // bases and capitals
  const double X = 18, Z = 8, H = 16;                         // outer walls
  const double cx = 15, cz = 5, t = 0.6;                      // arcade centre lines, thickness

  // Floor, outer walls (inner faces), roof with the courtyard opening.
  m.floor_rect(-X, X, -Z, Z, 0, h);
  m.grid({-X, 0, -Z}, {2 * X, 0, 0}, {0, H, 0}, cells(2 * X, h), cells(H, h));
  m.grid({-X, 0, Z}, {2 * X, 0, 0}, {0, H, 0}, cells(2 * X, h), cells(H, h));
  m.grid({-X, 0, -Z}, {0, 0, 2 * Z}, {0, H, 0}, cells(2 * Z, h), cells(H, h));
  m.grid({X, 0, -Z}, {0, 0, 2 * Z}, {0, H, 0}, cells(2 * Z, h), cells(H, h));
  const double ix = cx - t / 2, iz = cz - t / 2, ox = cx + t / 2, oz = cz + t / 2;
  m.floor_ring(-X, X, -Z, Z, -ix, ix, -iz, iz, H, h);
  // Upper gallery floor: slab 7.5..7.8 (underside reaches the arcade wall's gallery face).
  const double slab_lo = 7.5, slab_hi = 7.8;
  m.floor_ring(-X, X, -Z, Z, -ox, ox, -oz, oz, slab_lo, h);
  m.floor_ring(-X, X, -Z, Z, -ix, ix, -iz, iz, slab_hi, h);

  struct Storey {
    double y0, shaft_r, spring, top;
  };
  const Storey storeys[2] = {{0.0, 0.30, 4.8, slab_hi}, {slab_hi, 0.25, 12.05, H}};
  const int long_bays = 10, short_bays = 3;
  const double lb = 2 * cx / long_bays, sb = 2 * cz / short_bays;
  const double abacus = 0.45;  // half width of the block the arches spring from

  for (int si = 0; si < 2; ++si) {
    const Storey& st = storeys[si];
    // Columns: 11 on each long side, 2 more on each short side (corners shared).
    std::vector<std::pair<double, double>> cols;
    for (int i = 0; i <= long_bays; ++i)
      for (double z : {-cz, cz}) cols.push_back({-cx + lb * i, z});
    for (int j = 1; j < short_bays; ++j)
      for (double x : {-cx, cx}) cols.push_back({x, -cz + sb * j});
    const double ab_lo = st.spring - 0.2, cap_lo = ab_lo - 0.35, base_hi = st.y0 + 0.35;
    const double r = st.shaft_r;
    for (auto [px, pz] : cols) {
      if (ornate) {
        m.lathe(px, pz, {{r * 1.45, st.y0}, {r * 1.4, st.y0 + 0.12}, {r * 1.15, base_hi}}, sides, 0, false, false);
        std::vector<std::pair<double, double>> shaft;
        const int seg = cells(cap_lo - base_hi, hv);
        for (int k = 0; k <= seg; ++k) shaft.push_back({r, base_hi + (cap_lo - base_hi) * k / seg});
        shaft.front().first = r * 1.15;
        m.lathe(px, pz, shaft, sides, 0, false, false);
        m.lathe(px, pz, {{r, cap_lo}, {r * 1.1, cap_lo + 0.15}, {abacus * 0.98, ab_lo}}, sides, 0, false, false);
      } else {
        m.lathe(px, pz, {{r, st.y0}, {r, ab_lo}}, sides, 0, false, false);
      }
      // Abacus: a square block (a 4-sided lathe turned 45°).
      m.lathe(px, pz, {{abacus * std::sqrt(2.0), ab_lo}, {abacus * std::sqrt(2.0), st.spring}}, 4, kPi / 4, true,
              true);
    }
    // Arcade walls with one arch per bay. Long walls run past the corners by t/2 and are
    // capped there, so the corners are closed.
    for (double z : {-cz, cz}) {
      const WallFrame f{{0, 0, z}, {1, 0, 0}, {0, 0, 1}};
      for (int i = 0; i < long_bays; ++i) {
        const double a = -cx + lb * i, b = a + lb;
        arch_bay(m, f, i == 0 ? a - t / 2 : a, i == long_bays - 1 ? b + t / 2 : b, 0.5 * (a + b), st.spring, st.top,
                 0.5 * lb - abacus, t, arch_samples, h, i == 0, i == long_bays - 1);
      }
    }
    for (double x : {-cx, cx}) {
      const WallFrame f{{x, 0, 0}, {0, 0, 1}, {1, 0, 0}};
      for (int j = 0; j < short_bays; ++j) {
        const double a = -cz + sb * j, b = a + sb;
        arch_bay(m, f, a, b, 0.5 * (a + b), st.spring, st.top, 0.5 * sb - abacus, t, arch_samples, h, false, false);
      }
    }
    // Upper gallery: a parapet (1 m high, 0.3 thick) between the columns.
    if (si == 1) {
      const double ph = 1.0, pt = 0.15;
      auto parapet = [&](Vec3d a, Vec3d b, Vec3d n) {  // from a to b along the arcade, n across
        const Vec3d along = b - a;
        const double len = std::sqrt(dot(along, along));
        const int nu = cells(len, h), nv = cells(ph, h);
        m.grid(a + n * pt, along, {0, ph, 0}, nu, nv);
        m.grid(a - n * pt, along, {0, ph, 0}, nu, nv);
        m.grid(a + n * pt + Vec3d{0, ph, 0}, along, n * (-2 * pt), nu, 1);
      };
      for (double z : {-cz, cz})
        for (int i = 0; i < long_bays; ++i)
          parapet({-cx + lb * i + r, st.y0, z}, {-cx + lb * (i + 1) - r, st.y0, z}, {0, 0, 1});
      for (double x : {-cx, cx})
        for (int j = 0; j < short_bays; ++j)
          parapet({x, st.y0, -cz + sb * j + r}, {x, st.y0, -cz + sb * (j + 1) - r}, {1, 0, 0});
    }
  }

  // Vases in the courtyard (away from the centre line x = 0 above y = 1.5: free anyway).
  const int vsides = std::max(6, int(std::lround(24 * d)));
  const int vsegs = std::max(3, int(std::lround(16 * d)));
  for (double vx : {-11.0, 0.0, 11.0})
    for (double vz : {-3.2, 3.2}) {
      std::vector<std::pair<double, double>> prof;
      for (int k = 0; k <= vsegs; ++k) {
        const double u = double(k) / vsegs;
        const double rad = 0.22 + 0.28 * std::sin(kPi * (0.15 + 0.85 * u)) + 0.08 * u * u;
        prof.push_back({rad, 1.4 * u});
      }
      m.lathe(vx, vz, prof, vsides, 0, true, false);
    }
}

// ---- soup ------------------------------------------------------------------------------
// SIZE random triangles (exactly) in the box [-5, 5]³: sizes log-uniform from 1 cm to 2 m,
// one in six long and thin (up to 5× longer than wide by 100×), vertices clamped to the box.
void build_soup(Mesh& m, uint32_t n) {
  Rng rng(0x5eed0001);
  auto unit = [&] {
    for (;;) {
      Vec3d v{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      const double l2 = dot(v, v);
      if (l2 > 1e-4 && l2 <= 1) return v * (1 / std::sqrt(l2));
    }
  };
  auto clamp_box = [](Vec3d v) {
    return Vec3d{std::clamp(v.x, -5.0, 5.0), std::clamp(v.y, -5.0, 5.0), std::clamp(v.z, -5.0, 5.0)};
  };
  for (uint32_t i = 0; i < n; ++i) {
    const Vec3d c{rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5)};
    const double s = 0.01 * std::pow(200.0, rng.uniform());
    if (rng.next() % 6 == 0) {
      const Vec3d a = unit(), b = unit();
      Vec3d w = cross(a, b);
      const double wl = std::sqrt(dot(w, w));
      w = wl > 1e-6 ? w * (1 / wl) : Vec3d{a.y, -a.x, 0};
      const double len = s * rng.uniform(1, 5);
      m.tri(clamp_box(c - a * (0.5 * len)), clamp_box(c + a * (0.5 * len)), clamp_box(c + w * (0.01 * len)));
    } else {
      m.tri(clamp_box(c + unit() * (0.5 * s)), clamp_box(c + unit() * (0.5 * s)), clamp_box(c + unit() * (0.5 * s)));
    }
  }
}

// ---- spheres ---------------------------------------------------------------------------
// Eight UV spheres (radii 0.5..3) resting on a 40 × 40 ground plane; the budget is shared in
// proportion to surface area (even triangle density); the plane takes about 2 %.
void build_spheres(Mesh& m, uint32_t budget) {
  Rng rng(0x5eed0002);
  struct Ball {
    double x, z, r;
  };
  std::vector<Ball> balls;
  while (balls.size() < 8) {
    const double r = 0.5 + 2.5 * rng.uniform() * rng.uniform();
    const Ball b{rng.uniform(-17 + r, 17 - r), rng.uniform(-17 + r, 17 - r), r};
    bool ok = true;
    for (const Ball& o : balls) ok = ok && std::hypot(b.x - o.x, b.z - o.z) > b.r + o.r + 0.3;
    if (ok) balls.push_back(b);
  }
  const int g = std::max(1, int(std::lround(std::sqrt(0.01 * budget))));
  m.grid({-20, 0, -20}, {40, 0, 0}, {0, 0, 40}, g, g);
  const double left = std::max(0.0, double(budget) - 2.0 * g * g);
  double area = 0;
  for (const Ball& b : balls) area += b.r * b.r;
  for (const Ball& b : balls) {
    const double share = left * b.r * b.r / area;
    // A UV sphere of L latitude bands and 2L longitude segments has 4L(L-1) triangles.
    const int L = std::max(3, int(std::lround(0.5 + std::sqrt(0.25 + share / 4))));
    const int n = 2 * L;
    auto p = [&](int i, int k) {
      const double th = kPi * i / L, ph = 2 * kPi * (k % n) / n;
      if (i == 0) return Vec3d{b.x, 2 * b.r, b.z};  // exact poles
      if (i == L) return Vec3d{b.x, 0, b.z};
      return Vec3d{b.x + b.r * std::sin(th) * std::cos(ph), b.r + b.r * std::cos(th), b.z + b.r * std::sin(th) * std::sin(ph)};
    };
    for (int k = 0; k < n; ++k) m.tri(p(0, k), p(1, k), p(1, k + 1));
    for (int i = 1; i + 1 < L; ++i)
      for (int k = 0; k < n; ++k) m.quad(p(i, k), p(i + 1, k), p(i + 1, k + 1), p(i, k + 1));
    for (int k = 0; k < n; ++k) m.tri(p(L - 1, k), p(L, k), p(L - 1, k + 1));
  }
}

// ---- terrain ---------------------------------------------------------------------------
// A 100 × 100 m heightfield of N × N cells (2N² ≈ SIZE triangles), heights from five
// octaves of value noise (integer lattice hash, smoothstep blend), about ±12 m.
double lattice(int64_t x, int64_t z, uint64_t octave) {
  Rng r(uint64_t(x) * kSplitMixGamma ^ uint64_t(z) * 0xc2b2ae3d27d4eb4full ^ octave * 0x165667b19e3779f9ull);
  return r.uniform() * 2 - 1;
}
double value_noise(double x, double z, uint64_t octave) {
  const double fx = std::floor(x), fz = std::floor(z);
  const int64_t ix = int64_t(fx), iz = int64_t(fz);
  auto fade = [](double t) { return t * t * (3 - 2 * t); };
  const double u = fade(x - fx), v = fade(z - fz);
  const double a = lattice(ix, iz, octave), b = lattice(ix + 1, iz, octave);
  const double c = lattice(ix, iz + 1, octave), e = lattice(ix + 1, iz + 1, octave);
  return (a + (b - a) * u) * (1 - v) + (c + (e - c) * u) * v;
}
void build_terrain(Mesh& m, uint32_t budget) {
  const int n = std::max(2, int(std::lround(std::sqrt(budget / 2.0))));
  std::vector<Vec3d> pts(size_t(n + 1) * (n + 1));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -50 + 100.0 * i / n, z = -50 + 100.0 * j / n;
      double y = 0, amp = 8, freq = 1 / 25.0;
      for (uint64_t o = 0; o < 5; ++o, amp *= 0.5, freq *= 2) y += amp * value_noise(x * freq + 0.5, z * freq + 0.5, o);
      pts[size_t(j) * (n + 1) + i] = {x, y, z};
    }
  auto p = [&](int i, int j) { return pts[size_t(j) * (n + 1) + i]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.quad(p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
}

struct Generator {
  const char* name;
  uint32_t default_size;
};
constexpr Generator kGenerators[] = {{"atrium", 70'000}, {"soup", 10'000}, {"spheres", 50'000}, {"terrain", 65'000}};

}  // namespace

std::vector<std::string> procedural_scene_names() {
  std::vector<std::string> v;
  for (const Generator& g : kGenerators) v.push_back(g.name);
  return v;
}

Scene make_procedural_scene(const std::string& name, uint32_t size) {
  const Generator* gen = nullptr;
  for (const Generator& g : kGenerators)
    if (name == g.name) gen = &g;
  if (!gen) {
    std::string names;
    for (const Generator& g : kGenerators) names += std::string(names.empty() ? "" : ", ") + "proc:" + g.name;
    throw Error(fmt::format("unknown procedural scene '{}' (valid: {})", name, names));
  }
  if (size > kMaxProceduralSize)
    throw Error(fmt::format("proc:{}: size {} is too large (at most {} triangles)", name, size,
                            kMaxProceduralSize));
  const uint32_t budget = size ? size : gen->default_size;
  Mesh m;
  if (name == "atrium") {
    const double d = detail_for_budget(budget, build_atrium);
    Mesh c;
    c.count_only = true;
    build_atrium(c, d);
    m.tris.reserve(c.count);
    build_atrium(m, d);
  } else {
    m.tris.reserve(budget + 64);
    if (name == "soup") build_soup(m, budget);
    if (name == "spheres") build_spheres(m, budget);
    if (name == "terrain") build_terrain(m, budget);
  }
  Scene s;
  s.name = "proc:" + name;
  s.triangles = std::move(m.tris);
  return s;
}

}  // namespace raycode
