// The counting experiments of `raycode report` on one scene × builder (docs/report.md): 1.
// direction dependence, 3. outside vs inside, 6. the pictures (and the warp model when asked).
// Box tests are exact counts: these figures repeat run for run.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <tuple>

#include "common.hpp"
#include "progress.hpp"
#include "raycode/image.hpp"
#include "raycode/render.hpp"
#include "raycode/stats.hpp"
#include "report.hpp"

namespace raycode::cli {

namespace fs = std::filesystem;
using nlohmann::json;

json vec_json(Vec3f v) {
  return json::array({v.x, v.y, v.z});
}
json camera_json(const Camera& c) {
  return {
      {"eye", vec_json(c.eye)}, {"at", vec_json(c.at)}, {"up", vec_json(c.up)}, {"fov", c.fov_deg}};
}

Camera outside_camera(const Box3f& b) {
  Camera c;
  c.fov_deg = 50.f;
  c.at = b.center();
  const float radius = std::max(0.5f * length(b.extent()), 1e-30f);
  const float dist =
      1.05f * radius / std::sin(0.5f * c.fov_deg * std::numbers::pi_v<float> / 180.f);
  c.eye = c.at + normalize(Vec3f{1.f, 0.7f, 0.8f}) * dist;
  return c;
}

namespace {

// The picture's camera when none is given: of the default view, two views from the centre along
// the longest horizontal axis and the outside view, the one that sees the most distinct
// triangles from their front (a view from inside a closed object sees only back faces, one
// against a wall few triangles).
std::pair<Camera, std::string> choose_picture_camera(const Scene& scene, const Accel& accel) {
  const Box3f b = scene.bounds();
  const int axis = b.extent().x >= b.extent().z ? 0 : 2;
  Vec3f reach{0.f, 0.f, 0.f};
  (axis == 0 ? reach.x : reach.z) = 0.5f * (axis == 0 ? b.extent().x : b.extent().z);
  std::vector<std::pair<Camera, std::string>> candidates = {{default_camera(b), "default view"}};
  for (float sign : {1.f, -1.f}) {
    Camera c;
    c.eye = b.center();
    c.at = b.center() + reach * sign;
    candidates.push_back({c, sign > 0 ? "from the centre, forward" : "from the centre, backward"});
  }
  candidates.push_back({outside_camera(b), "outside view"});
  size_t best = 0, best_score = 0;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const std::vector<Ray> rays = primary_rays(candidates[k].first, 64, 48);
    std::vector<Hit> hits(rays.size());
    trace(accel, rays, hits, {.method = Method::StackDist, .mode = HitMode::Closest});
    std::vector<uint32_t> seen;
    for (size_t i = 0; i < rays.size(); ++i) {
      if (!hits[i].is_hit()) continue;
      const Triangle& t = scene.triangles[hits[i].prim];
      if (dot(cross(t.v1 - t.v0, t.v2 - t.v0), rays[i].dir) < 0.f) seen.push_back(hits[i].prim);
    }
    std::sort(seen.begin(), seen.end());
    const size_t score = size_t(std::unique(seen.begin(), seen.end()) - seen.begin());
    if (score > best_score) best = k, best_score = score;
  }
  return candidates[best];
}

// The counters of one ray set, as results.json stores them.
json set_json(const CounterSummary& c, uint64_t rays) {
  const double total = c.box_tests > 0 ? c.box_tests : 1.0;
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(); };
  return {{"rays", rays},
          {"box_tests", c.box_tests},
          {"oracle", opt(c.oracle)},
          {"box_tests_per_oracle", opt(c.box_tests_per_oracle)},
          {"node_visits", c.node_visits},
          {"tri_tests", c.tri_tests},
          {"parent_steps", c.parent_steps},
          {"shares",
           {{"entered", c.box_entered / total},
            {"beside", c.box_beside / total},
            {"behind", c.box_behind / total},
            {"beyond", c.box_beyond / total}}}};
}

// Counting run of `m` over rays with the given oracle counts.
CounterSummary count(const Accel& accel, std::span<const Ray> rays, Method m,
                     std::span<const uint32_t> oracle, std::vector<RayCounters>* keep = nullptr) {
  std::vector<Hit> hits(rays.size());
  std::vector<RayCounters> ctr;
  trace(accel, rays, hits, {.method = m, .mode = HitMode::Closest}, &ctr);
  CounterSummary s = summarize_counters(ctr, oracle);
  if (keep) *keep = std::move(ctr);
  return s;
}

// The oracle of a ray set (closest hits by stack-dist).
std::vector<uint32_t> oracle_of(const Accel& accel, std::span<const Ray> rays) {
  std::vector<Hit> hits(rays.size());
  trace(accel, rays, hits, {.method = Method::StackDist, .mode = HitMode::Closest});
  return oracle_counts(accel, rays, hits);
}

}  // namespace

json run_scene_builder(ReportScene& in, const Accel& accel, const std::vector<Method>& methods,
                       const ReportSizes& z, const std::string& out_dir, uint64_t seed, bool warp) {
  const Scene& scene = in.scene;
  const Builder builder = accel.builder;
  const std::string tag = fmt::format("{} {}", scene.name, builder_id(builder));
  if (!in.picture) std::tie(in.picture, in.picture_choice) = choose_picture_camera(scene, accel);
  const Camera& picture = *in.picture;

  json b = {{"builder", builder_id(builder)},   {"build_ms", accel.stats.build_ms},
            {"nodes", accel.stats.nodes},       {"leaves", accel.stats.leaves},
            {"depth", accel.stats.depth},       {"refs", accel.stats.refs},
            {"sah_cost", accel.stats.sah_cost}, {"peak_build_bytes", accel.stats.peak_bytes}};
  json layout_bytes = json::object();
  for (Method m : methods)
    layout_bytes[std::string(layout_id(layout_of(m)))] = accel.layout_bytes(m);
  b["layout_bytes"] = layout_bytes;
  // What --method auto would trace on this accel: the report shows the default's choice.
  const MethodChoice choice = choose_method(accel, WideIsa::Auto);
  b["auto_method"] = {{"method", method_id(choice.method)},
                      {"isa", wide_isa_id(best_wide_isa())},
                      {"reason", std::string(choice.reason)}};
  json per_method = json::object();
  for (Method m : methods)
    per_method[std::string(method_id(m))] = {{"layout", layout_id(layout_of(m))},
                                             {"layout_bytes", accel.layout_bytes(m)}};

  // 1. Direction dependence: parallel rays from 64 Fibonacci directions and the 8 diagonals.
  std::vector<Vec3f> dirs = fibonacci_directions(kSphereDirs);
  for (Vec3f d : octant_diagonals()) dirs.push_back(d);
  {
    std::map<Method, std::vector<double>> ratio, box, behind;
    Progress p(fmt::format("{}: {} directions", tag, dirs.size()), dirs.size() * methods.size());
    for (Vec3f d : dirs) {
      RayGenOptions o;
      o.kind = RayKind::Dir;
      o.dir = d;
      o.width = o.height = z.dir_side;
      o.seed = seed;
      const std::vector<Ray> rays = generate_rays(scene, accel, o);
      const std::vector<uint32_t> oracle = oracle_of(accel, rays);
      for (Method m : methods) {
        const CounterSummary c = count(accel, rays, m, oracle);
        ratio[m].push_back(c.box_tests_per_oracle.value_or(NAN));
        box[m].push_back(c.box_tests);
        behind[m].push_back(c.box_tests > 0 ? c.box_behind / c.box_tests : 0.0);
        p.advance();
      }
    }
    json dirs_json = json::array();
    for (Vec3f d : dirs) dirs_json.push_back(vec_json(d));
    for (Method m : methods) {
      // Summaries over the directions whose rays met something (the oracle is not 0).
      std::vector<std::pair<double, size_t>> v;
      for (size_t k = 0; k < dirs.size(); ++k)
        if (std::isfinite(ratio[m][k])) v.push_back({ratio[m][k], k});
      std::sort(v.begin(), v.end());
      json dj = {{"dirs", dirs_json}, {"box_tests", box[m]}, {"behind_share", behind[m]}};
      json r = json::array();
      for (double x : ratio[m]) r.push_back(std::isfinite(x) ? json(x) : json());
      dj["box_tests_per_oracle"] = r;
      if (v.empty()) {
        for (const char* k : {"best", "median", "worst", "spread", "best_dir", "worst_dir"})
          dj[k] = nullptr;
      } else {
        dj["best"] = v.front().first;
        dj["worst"] = v.back().first;
        const size_t h = v.size() / 2;
        dj["median"] = v.size() % 2 ? v[h].first : 0.5 * (v[h - 1].first + v[h].first);
        dj["spread"] = v.back().first / v.front().first;
        dj["best_dir"] = vec_json(dirs[v.front().second]);
        dj["worst_dir"] = vec_json(dirs[v.back().second]);
      }
      per_method[std::string(method_id(m))]["direction"] = dj;
    }
  }

  // 3. Outside vs inside: primary rays from a camera outside the scene, and rays in every
  // direction from the centre and the points given.
  {
    const Camera cam = outside_camera(scene.bounds());
    const std::vector<Ray> rays = primary_rays(cam, z.outside_width, z.outside_height);
    const std::vector<uint32_t> oracle = oracle_of(accel, rays);
    Progress p(fmt::format("{}: outside rays", tag), methods.size());
    for (Method m : methods) {
      per_method[std::string(method_id(m))]["outside"] =
          set_json(count(accel, rays, m, oracle), rays.size());
      p.advance();
    }
  }
  {
    std::vector<Ray> rays;
    for (const auto& [label, origin] : in.inside) {
      RayGenOptions o;
      o.kind = RayKind::Inside;
      o.origin = origin;
      o.width = z.inside_rays;
      o.height = 1;
      o.seed = seed;
      const std::vector<Ray> r = generate_rays(scene, accel, o);
      rays.insert(rays.end(), r.begin(), r.end());
    }
    const std::vector<uint32_t> oracle = oracle_of(accel, rays);
    Progress p(fmt::format("{}: inside rays", tag), methods.size());
    for (Method m : methods) {
      std::vector<RayCounters> ctr;
      json j = set_json(count(accel, rays, m, oracle, &ctr), rays.size());
      json points = json::array();
      for (size_t k = 0; k < in.inside.size(); ++k) {
        const size_t n = z.inside_rays, at = k * n;
        json pj = set_json(
            summarize_counters(std::span(ctr).subspan(at, n), std::span(oracle).subspan(at, n)), n);
        pj["label"] = in.inside[k].first;
        pj["origin"] = vec_json(in.inside[k].second);
        points.push_back(pj);
      }
      j["points"] = points;
      per_method[std::string(method_id(m))]["inside"] = j;
      p.advance();
    }
  }

  if (warp) {  // the warp model of the speed section's rays: primary as 8x4 pixel tiles
    for (RayKind kind : {RayKind::Primary, RayKind::Diffuse}) {
      RayGenOptions o;
      o.kind = kind;
      o.camera = picture;
      o.width = z.speed_width;
      o.height = z.speed_height;
      o.seed = seed;
      const std::vector<Ray> rays = generate_rays(scene, accel, o);
      WarpOrder order;
      if (kind == RayKind::Primary) {
        order.width = z.speed_width;
        order.height = z.speed_height;
      }
      for (Method m : methods)
        per_method[std::string(method_id(m))]["warp_model"][std::string(ray_kind_id(kind))] =
            warp_model_json(warp_model(accel, m, rays, HitMode::Closest, order), order);
    }
  }

  // 6. Pictures: the shaded image, and per method the box tests per pixel on one scale.
  {
    const std::string stem = fmt::format("img/{}-{}", file_stem(scene.name), builder_id(builder));
    Progress p(fmt::format("{}: pictures", tag), methods.size() + 1);
    ShadeOptions so;
    so.ao_samples = z.ao_samples;
    so.seed = seed;
    const Image shaded =
        render_shaded(scene, accel, picture, z.picture_width, z.picture_height, so);
    write_png((fs::path(out_dir) / (stem + "-shaded.png")).string(), shaded);
    b["shaded_image"] = stem + "-shaded.png";
    p.advance();
    const std::vector<Ray> rays = primary_rays(picture, z.picture_width, z.picture_height);
    std::map<Method, std::vector<uint32_t>> values;
    float scale = 1.f;
    for (Method m : methods) {
      std::vector<RayCounters> ctr;
      count(accel, rays, m, {}, &ctr);
      std::vector<uint32_t>& v = values[m];
      for (const RayCounters& c : ctr) v.push_back(heat_value(c, HeatQuantity::BoxTests));
      scale = std::max(scale, heat_scale_max(v));
    }
    json images = json::object();
    for (Method m : methods) {
      const std::string file = fmt::format("{}-heat-{}.png", stem, method_id(m));
      write_png((fs::path(out_dir) / file).string(),
                render_heat_map(values[m], z.picture_width, z.picture_height, scale,
                                fmt::format("box tests / ray ({})", method_id(m))));
      images[std::string(method_id(m))] = file;
      p.advance();
    }
    b["heat"] = {{"quantity", heat_quantity_id(HeatQuantity::BoxTests)},
                 {"scale_max", scale},
                 {"images", images}};
  }
  b["methods"] = per_method;
  return b;
}

}  // namespace raycode::cli
