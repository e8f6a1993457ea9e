// The raycode CLI end to end: rays → trace → hits and stats files, checked against the library;
// bad inputs give a non-zero exit and one clear line on stderr.
#include <gtest/gtest.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "raycode/npy.hpp"
#include "raycode/raygen.hpp"
#include "raycode/render.hpp"
#include "raycode/trace.hpp"
#include "cli_run.hpp"
#include "support.hpp"

using namespace raycode;
using namespace raycode::test;
namespace fs = std::filesystem;

namespace {

const char* const kScene = "proc:atrium";

}  // namespace

TEST(Cli, RaysTraceMatchesLibrary) {
  const fs::path dir = test::temp_dir("cli_roundtrip");
  const Scene scene = load_scene(kScene);
  const Accel accel = build_accel(scene, Builder::Sah);
  for (const char* kind : {"primary", "diffuse"}) {
    const fs::path rays_file = dir / (std::string(kind) + ".npy");
    RunResult r = run_cli(fmt::format("rays {} --kind {} --width 40 --height 30 --seed 5 --out {}", kScene,
                                      kind, q(rays_file)),
                          dir);
    ASSERT_EQ(r.rc, 0) << r.err;
    // The file holds exactly what the library generates with the same options.
    RayGenOptions o;
    o.kind = parse_ray_kind(kind);
    o.width = 40;
    o.height = 30;
    o.seed = 5;
    const std::vector<Ray> expected_rays = generate_rays(scene, accel, o);
    const std::vector<Ray> rays = read_rays_npy(rays_file);
    ASSERT_GT(rays.size(), 0u);
    EXPECT_EQ(raw(rays), raw(expected_rays)) << kind;

    const fs::path hits_file = dir / (std::string(kind) + "_hits.npy"), stats_file = dir / "stats.json";
    r = run_cli(fmt::format("trace --scene {} --rays {} --method stack-dist --repeat 1 --count --out {} --stats {}",
                            kScene, q(rays_file), q(hits_file), q(stats_file)),
                dir);
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::vector<Hit> hits = read_hits_npy(hits_file);
    std::vector<Hit> expected(rays.size());
    trace(accel, rays, expected, {.method = Method::StackDist, .mode = HitMode::Closest});
    ASSERT_EQ(hits.size(), expected.size());
    EXPECT_EQ(raw(hits), raw(expected)) << kind << ": CLI hits differ from the library's";
    size_t hit_count = 0;
    for (const Hit& h : hits) hit_count += h.is_hit();
    EXPECT_GT(hit_count, 0u) << kind;

    const nlohmann::json j = nlohmann::json::parse(slurp(stats_file));
    ASSERT_TRUE(j.is_object());
    for (const char* key : {"scene", "triangles", "builder", "method", "mode", "device", "threads", "rays",
                            "seconds", "rays_per_s", "build_ms", "nodes", "bytes", "sah_cost", "refs",
                            "counters"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["rays"].get<uint64_t>(), rays.size());
    EXPECT_EQ(j["triangles"].get<uint64_t>(), scene.triangles.size());
    EXPECT_EQ(j["method"], "stack-dist");
    EXPECT_EQ(j["device"].get<std::string>().rfind("cpu: ", 0), 0u);
    EXPECT_GT(j["rays_per_s"].get<double>(), 0.0);
    EXPECT_EQ(j["bytes"].get<uint64_t>(), accel.layout_bytes(Method::StackDist));
    const auto& c = j["counters"];
    for (const char* key : {"node_visits", "box_tests", "tri_tests", "parent_steps", "oracle",
                            "box_tests_per_oracle", "box_tests_p50", "box_tests_p90", "box_tests_p99",
                            "node_visits_p50", "node_visits_p90", "node_visits_p99"})
      EXPECT_TRUE(c.contains(key)) << key;
    // Every correct closest-hit traversal tests at least the oracle's boxes.
    EXPECT_GE(c["box_tests_per_oracle"].get<double>(), 1.0);
    EXPECT_LE(c["box_tests_p50"].get<uint32_t>(), c["box_tests_p99"].get<uint32_t>());
  }
}

TEST(Cli, SeveralMethodsWriteOneFileEachAndAnArray) {
  const fs::path dir = test::temp_dir("cli_methods");
  const fs::path rays_file = dir / "r.npy";
  ASSERT_EQ(run_cli(fmt::format("rays {} --kind inside --width 16 --height 16 --out {}", kScene, q(rays_file)), dir).rc, 0);
  const RunResult r = run_cli(fmt::format("trace --scene {} --rays {} --method stack-dist,brute --repeat 1 "
                                          "--out {} --stats {}", kScene, q(rays_file), q(dir / "h.npy"),
                                          q(dir / "s.json")), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "s.json"));
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["method"], "stack-dist");
  EXPECT_EQ(j[1]["method"], "brute");
  // Closest hits of a BVH method and brute force agree in t bit for bit.
  const std::vector<Hit> a = read_hits_npy(dir / "h.stack-dist.npy"), b = read_hits_npy(dir / "h.brute.npy");
  ASSERT_EQ(a.size(), 256u);
  ASSERT_EQ(b.size(), 256u);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(std::memcmp(&a[i].t, &b[i].t, 4), 0) << i;
}

TEST(Cli, InfoAndBenchRun) {
  const fs::path dir = test::temp_dir("cli_info");
  RunResult r = run_cli(fmt::format("info proc:soup --builder all --json {}", q(dir / "info.json")), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "info.json"));
  EXPECT_EQ(j["builders"].size(), 3u);
  EXPECT_GT(j["triangles"].get<uint64_t>(), 0u);
  r = run_cli(fmt::format("bench proc:soup --methods stack-dist --kinds primary,inside --width 16 --height 16 "
                          "--repeat 1 --json {}", q(dir / "bench.json")), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const char* embree_ids[] = {"embree-default", "embree-high", "embree-robust"};
  for (const char* id : embree_ids) {
#if RAYCODE_HAVE_EMBREE
    EXPECT_NE(r.out.find(id), std::string::npos) << r.out;
#else
    EXPECT_EQ(r.out.find(id), std::string::npos) << r.out;
#endif
  }
  const nlohmann::json b = nlohmann::json::parse(slurp(dir / "bench.json"));
  EXPECT_FALSE(b["results"].empty());
  for (const auto& row : b["results"]) {
    EXPECT_GT(row["rays_per_s"].get<double>(), 0.0);
    EXPECT_NEAR(row["ns_per_ray"].get<double>(), 1e9 / row["rays_per_s"].get<double>(),
                1e-6 * row["ns_per_ray"].get<double>());
    if (row.contains("counters"))
      EXPECT_NEAR(row["ns_per_box_test"].get<double>(),
                  row["ns_per_ray"].get<double>() / row["counters"]["box_tests"].get<double>(), 1e-9);
    else
      EXPECT_TRUE(row["ns_per_box_test"].is_null());
  }
#if RAYCODE_HAVE_EMBREE
  EXPECT_EQ(b["embree"], nlohmann::json(std::vector<std::string>(std::begin(embree_ids), std::end(embree_ids))));
#else
  EXPECT_TRUE(b["embree"].is_null());
#endif
}


TEST(Cli, BadInputsFailWithOneLine) {
  const fs::path dir = test::temp_dir("cli_bad");
  const fs::path good = dir / "good.npy";
  write_rays_npy(good, {{{0.f, 1.f, 0.f}, 0.f, {1.f, 0.f, 0.f}, INFINITY}});
  expect_clean_failure(run_cli(fmt::format("trace --scene {} --rays {}", q(dir / "absent.obj"), q(good)), dir),
                       "absent.obj", "missing scene file");
  expect_clean_failure(run_cli(fmt::format("trace --scene {} --rays {} --method warp-drive", kScene, q(good)), dir),
                       "unknown method", "unknown method");
  expect_clean_failure(run_cli(fmt::format("trace --scene {} --rays {}", kScene, q(dir / "absent.npy")), dir),
                       "cannot open", "missing rays file");

  const fs::path nan_file = dir / "nan.npy", zero_file = dir / "zero.npy";
  write_rays_npy(nan_file, {{{0.f, 1.f, 0.f}, 0.f, {1.f, 0.f, 0.f}, INFINITY},
                            {{NAN, 1.f, 0.f}, 0.f, {1.f, 0.f, 0.f}, INFINITY}});
  write_rays_npy(zero_file, {{{0.f, 1.f, 0.f}, 0.f, {0.f, 0.f, 0.f}, INFINITY}});
  expect_clean_failure(run_cli(fmt::format("trace --scene {} --rays {}", kScene, q(nan_file)), dir), "NaN", "NaN ray");
  expect_clean_failure(run_cli(fmt::format("trace --scene {} --rays {}", kScene, q(zero_file)), dir), "zero",
                       "zero-direction ray");

  // A float64 (N, 8) array, as np.save would write it.
  const fs::path f64 = dir / "f64.npy", trunc = dir / "trunc.npy", garbage = dir / "garbage.npy";
  {
    std::string bytes = npy_header_v1("'<f8'", false, {1, 8});
    const double row[8] = {0, 1, 0, 0, 1, 0, 0, 1e30};
    bytes.append(reinterpret_cast<const char*>(row), sizeof(row));
    std::ofstream(f64, std::ios::binary) << bytes;
    const std::string full = slurp(good);
    std::ofstream(trunc, std::ios::binary) << full.substr(0, full.size() - 5);
    std::ofstream(garbage, std::ios::binary) << "this is not a ray file\n\x01\x02\x03";
  }
  expect_clean_failure(run_cli(fmt::format("trace --scene {} --rays {}", kScene, q(f64)), dir), "dtype", "float64 rays");
  expect_clean_failure(run_cli(fmt::format("trace --scene {} --rays {}", kScene, q(trunc)), dir), "truncated",
                       "truncated rays");
  expect_clean_failure(run_cli(fmt::format("trace --scene {} --rays {}", kScene, q(garbage)), dir), "not an npy",
                       "garbage rays");
  expect_clean_failure(run_cli(fmt::format("rays {} --kind sideways --out {}", kScene, q(dir / "x.npy")), dir),
                       "unknown ray kind", "unknown ray kind");
  expect_clean_failure(run_cli(fmt::format("rays {} --eye 1,2 --out {}", kScene, q(dir / "x.npy")), dir), "--eye",
                       "malformed vector");
  expect_clean_failure(run_cli("trace", dir), "--rays", "missing required option");
  expect_clean_failure(run_cli("frobnicate", dir), "frobnicate", "unknown subcommand");
}

TEST(Cli, ReportChecksItsInputsBeforeAnyWork) {
  const fs::path dir = test::temp_dir("cli_report_bad");
  const fs::path out = dir / "report";
  const auto report = [&](const std::string& args) {
    return run_cli(fmt::format("report --quick --scene proc:soup:200 --out {} {}", q(out), args), dir);
  };
  expect_clean_failure(report("--methods stack-dist,warp-drive"), "warp-drive", "unknown method");
  expect_clean_failure(report("--builder sah,octree"), "octree", "unknown builder");
  expect_clean_failure(report("--inside 1,2"), "--inside", "malformed point");
  expect_clean_failure(report("--inside nan,0,0"), "finite", "NaN point");
  expect_clean_failure(report("--eye 0,0"), "--eye", "malformed camera");
  expect_clean_failure(
      run_cli(fmt::format("report --quick --scene {} --out {}", q(dir / "absent.obj"), q(out)), dir),
      "absent.obj", "unreadable scene");
  EXPECT_FALSE(fs::exists(out)) << "nothing is written before the inputs are checked";
  // An output folder it cannot make: a path under a regular file.
  std::ofstream(dir / "file.txt") << "x";
  expect_clean_failure(
      run_cli(fmt::format("report --quick --scene proc:soup:200 --out {}", q(dir / "file.txt" / "r")), dir),
      "--out", "output under a file");
  // No Python that can import raycode.report: said, with the fix, before the measurements start.
  const std::string no_python =
      fmt::format("env RAYCODE_PYTHON={} '{}' report --quick --scene proc:soup:200 --out {} >{} 2>{}",
                  q(dir / "no-such-python"), RAYCODE_CLI_PATH, q(out), q(dir / "o.txt"), q(dir / "e.txt"));
  const int status = std::system(no_python.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  const std::string err = slurp(dir / "e.txt");
  EXPECT_NE(err.find("cannot import raycode.report"), std::string::npos) << err;
  EXPECT_NE(err.find("RAYCODE_PYTHON"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out / "results.json"));
}

TEST(Cli, HostileOptionsFailWithOneLine) {
  const fs::path dir = test::temp_dir("cli_hostile_opts");
  const fs::path rays = dir / "r.npy";
  // Enough rays for the traced run to go through a task arena.
  write_rays_npy(rays, std::vector<Ray>(256, Ray{{0.f, 1.f, 0.f}, 0.f, {1.f, 0.f, 0.f}, INFINITY}));
  // Thread counts past oneTBB's limit crashed it; past 2^31 they wrapped.
  for (const char* n : {"65537", "2147483648", "4294967295", "4294967296", "99999999999999999999999"}) {
    const RunResult r = run_cli(fmt::format("trace --scene proc:soup --rays {} --repeat 1 --threads {}", q(rays), n), dir);
    expect_clean_failure(r, "maximum of 65536", std::string("--threads ") + n);
    EXPECT_EQ(r.rc, 1) << n;
    EXPECT_NE(r.err.find(n), std::string::npos) << r.err;
  }
  expect_clean_failure(run_cli(fmt::format("trace --scene proc:soup --rays {} --threads -1", q(rays)), dir),
                       "not a thread count", "--threads -1");
  ASSERT_EQ(run_cli(fmt::format("trace --scene proc:soup --rays {} --repeat 1 --threads 65536", q(rays)), dir).rc, 0);
  expect_clean_failure(run_cli("bench proc:soup --methods stack-dist --kinds inside --width 4 --height 4 "
                               "--repeat 1 --threads-list 1,70000", dir),
                       "maximum of 65536", "--threads-list 70000");
  // Rays files that are not regular files, or loop, are refused before anything is read.
  expect_clean_failure(run_cli("trace --rays /dev/zero", dir), "not a regular file", "--rays /dev/zero");
  fs::create_symlink(dir / "b.npy", dir / "a.npy");
  fs::create_symlink(dir / "a.npy", dir / "b.npy");
  expect_clean_failure(run_cli(fmt::format("trace --rays {}", q(dir / "a.npy")), dir), "symbolic link loop",
                       "symlink loop");
  // Finite non-zero vectors whose squared length leaves float's range are still directions.
  for (const char* d : {"1e30,0,1e30", "1e-40,0,0", "3e38,-3e38,3e38"}) {
    const RunResult r = run_cli(fmt::format("rays proc:soup --kind dir --dir {} --width 2 --height 2 --out {}", d,
                                            q(dir / "d.npy")), dir);
    ASSERT_EQ(r.rc, 0) << d << ": " << r.err;
    for (const Ray& ray : read_rays_npy(dir / "d.npy"))
      EXPECT_NEAR(std::sqrt(ray.dir.x * ray.dir.x + ray.dir.y * ray.dir.y + ray.dir.z * ray.dir.z), 1.0, 1e-6) << d;
  }
  ASSERT_EQ(run_cli(fmt::format("rays proc:soup --eye 0,0,0 --at 1e-30,1e-30,0 --up 0,1e30,0 --width 2 "
                                "--height 2 --out {}", q(dir / "d.npy")), dir).rc, 0);
  expect_clean_failure(run_cli(fmt::format("rays proc:soup --kind dir --dir 0,0,0 --out {}", q(dir / "d.npy")), dir),
                       "non-zero", "zero --dir");
}

TEST(Cli, OutputsAreCheckedFirstAndReplacedWhole) {
  const fs::path dir = test::temp_dir("cli_hostile_out");
  const fs::path rays = dir / "r.npy";
  ASSERT_EQ(run_cli(fmt::format("rays proc:soup --kind inside --width 32 --height 32 --out {}", q(rays)), dir).rc, 0);
  const std::string trace = fmt::format("trace --scene proc:soup --rays {} --repeat 1 ", q(rays));
  // The same file twice.
  expect_clean_failure(run_cli(trace + fmt::format("--out {} --stats {}", q(dir / "x"), q(dir / "x")), dir),
                       "same file", "--out == --stats");
  expect_clean_failure(run_cli(trace + fmt::format("--out {} --stats {}", q(dir / "x"), q(dir / "." / "x")), dir),
                       "same file", "--out == --stats through ./");
  expect_clean_failure(run_cli(trace + fmt::format("--method stack-dist,brute --out {} --stats {}", q(dir / "h.npy"),
                                                   q(dir / "h.brute.npy")), dir),
                       "same file", "a method's hits == --stats");
  EXPECT_FALSE(fs::exists(dir / "x"));
  // Unwritable outputs are reported before tracing (brute on 1024 rays would print its line).
  const RunResult r = run_cli(trace + fmt::format("--method brute --out {}", q(dir / "absent" / "h.npy")), dir);
  expect_clean_failure(r, "absent", "--out in a missing folder");
  EXPECT_EQ(r.out.find("brute"), std::string::npos) << r.out;
  expect_clean_failure(run_cli(trace + fmt::format("--out {}", q(dir)), dir), "folder", "--out a folder");
  // A failing --stats leaves none of the hits files behind.
  expect_clean_failure(run_cli(trace + fmt::format("--method stack-dist,brute --out {} --stats {}", q(dir / "m.npy"),
                                                   q(dir)), dir), "folder", "--stats a folder");
  EXPECT_FALSE(fs::exists(dir / "m.stack-dist.npy"));
  EXPECT_FALSE(fs::exists(dir / "m.brute.npy"));
  // A write cut short (ulimit -f: EFBIG, not SIGXFSZ) keeps the previous file and leaves no temporary.
  ASSERT_EQ(run_cli(trace + fmt::format("--out {}", q(dir / "h.npy")), dir).rc, 0);
  const std::string before = slurp(dir / "h.npy");
  ASSERT_GT(before.size(), 10240u);
  const std::string cmd = fmt::format("(ulimit -f 8; '{}' {} --out {} >/dev/null 2>{})", RAYCODE_CLI_PATH, trace,
                                      q(dir / "h.npy"), q(dir / "cut_err.txt"));
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = slurp(dir / "cut_err.txt");
  EXPECT_EQ(err.rfind("raycode: error: ", 0), 0u) << err;
  EXPECT_NE(err.find("File too large"), std::string::npos) << err;
  EXPECT_EQ(slurp(dir / "h.npy"), before);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

namespace {

// The width and height of a PNG file from its IHDR chunk (after the 8-byte magic, the chunk's
// length and type); nullopt when the file does not start like a PNG.
std::optional<std::pair<uint32_t, uint32_t>> png_size(const std::string& bytes) {
  if (bytes.size() < 24 || bytes.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0 ||
      bytes.compare(12, 4, "IHDR") != 0)
    return std::nullopt;
  auto be32 = [&](size_t at) {
    uint32_t v = 0;
    for (size_t k = 0; k < 4; ++k) v = (v << 8) | uint8_t(bytes[at + k]);
    return v;
  };
  return std::pair{be32(16), be32(20)};
}

}  // namespace

TEST(Cli, RenderWritesShadedAndHeatImages) {
  const fs::path dir = test::temp_dir("cli_render");
  RunResult r = run_cli(fmt::format("render {} --width 40 --height 30 --ao-samples 4 --out {}", kScene,
                                    q(dir / "shaded.png")), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("shaded.png: 40x30"), std::string::npos) << r.out;
  auto size = png_size(slurp(dir / "shaded.png"));
  ASSERT_TRUE(size);
  EXPECT_EQ(*size, std::pair(40u, 30u));
  for (const char* q_id : {"box_tests", "node_visits", "tri_tests"}) {
    const fs::path out = dir / fmt::format("heat_{}.png", q_id);
    r = run_cli(fmt::format("render {} --width 40 --height 30 --method raycode-geo --builder sbvh --heat {} --out {}",
                            kScene, q_id, q(out)),
                dir);
    ASSERT_EQ(r.rc, 0) << q_id << ": " << r.err;
    const uint32_t width = 40 + heat_bar_width(30, heat_quantity_label(parse_heat_quantity(q_id)));
    EXPECT_NE(r.out.find(fmt::format("{}x30 heat map", width)), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("mean"), std::string::npos) << r.out;
    size = png_size(slurp(out));
    ASSERT_TRUE(size) << q_id;
    EXPECT_EQ(*size, std::pair(width, 30u)) << q_id;
  }
  r = run_cli(fmt::format("render {} --width 40 --height 30 --heat box_tests --scale-max 7.5 --out {}", kScene,
                          q(dir / "scaled.png")), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("scale 0..7.5"), std::string::npos) << r.out;
}

TEST(Cli, RenderChecksItsInputsBeforeLoading) {
  const fs::path dir = test::temp_dir("cli_render_bad");
  const std::string out = q(dir / "img.png");
  // An absent scene is named only when every option is good: the options are checked first.
  const std::string absent = q(dir / "absent.obj");
  const auto render = [&](const std::string& args) {
    return run_cli(fmt::format("render {} {}", absent, args), dir);
  };
  expect_clean_failure(render("--method warp-drive --out " + out), "warp-drive", "unknown method");
  expect_clean_failure(render("--method all --out " + out), "one method", "--method all");
  expect_clean_failure(render("--builder octree --out " + out), "octree", "unknown builder");
  expect_clean_failure(render("--heat parent_steps --out " + out), "box_tests", "unknown heat quantity");
  expect_clean_failure(render("--heat box_tests --scale-max 0 --out " + out), "--scale-max", "zero scale");
  expect_clean_failure(render("--width 0 --out " + out), "--width", "zero width");
  expect_clean_failure(render("--width 65536 --height 65536 --out " + out), "too many", "absurd size");
  expect_clean_failure(render("--width 30000 --height 30000 --heat tri_tests --out " + out), "too large",
                       "a PNG past stb's limits");
  expect_clean_failure(render("--threads 70000 --out " + out), "maximum of 65536", "too many threads");
  expect_clean_failure(render("--eye 1,2 --out " + out), "--eye", "malformed --eye");
  expect_clean_failure(render("--out " + q(dir / "img.jpg")), ".png", "--out not .png");
  expect_clean_failure(render("--out " + q(dir / "absent" / "img.png")), "absent", "--out in a missing folder");
  fs::create_directory(dir / "folder.png");
  expect_clean_failure(render("--out " + q(dir / "folder.png")), "folder", "--out a folder");
  if (::geteuid() != 0) {  // root writes anywhere
    const fs::path locked = dir / "locked";
    fs::create_directory(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
    expect_clean_failure(render("--out " + q(locked / "img.png")), "cannot write", "--out in a read-only folder");
    fs::permissions(locked, fs::perms::owner_all);
    EXPECT_TRUE(fs::is_empty(locked));
    fs::remove(locked);
  }
  expect_clean_failure(run_cli(fmt::format("render {} --width 8 --height 8 --out {}", absent, out), dir),
                       "absent.obj", "unreadable scene");
  expect_clean_failure(run_cli("render --width 8 --height 8", dir), "--out", "no --out");
  // After loading: a camera primary_rays refuses, before the build.
  expect_clean_failure(run_cli(fmt::format("render proc:soup --fov 180 --out {}", out), dir), "--fov", "fov 180");
  expect_clean_failure(run_cli(fmt::format("render proc:soup --eye 1,1,1 --at 1,1,1 --out {}", out), dir),
                       "non-zero", "eye == at");
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "stdout.txt" || name == "stderr.txt" || name == "folder.png") << "written: " << name;
  }
}

// gpu-stack-aila is GPU only: the CPU says so in one line; "all" on the CPU leaves it out; the
// warp model of bench takes it.
TEST(Cli, GpuOnlyMethodAndWarpModel) {
  const fs::path dir = test::temp_dir("cli_gpu_only");
  const fs::path good = dir / "good.npy";
  write_rays_npy(good, {{{0.f, 1.f, 0.f}, 0.f, {1.f, 0.f, 0.f}, INFINITY}});
  expect_clean_failure(
      run_cli(fmt::format("trace --scene {} --rays {} --device cpu --method gpu-stack-aila", kScene, q(good)), dir),
      "method 'gpu-stack-aila' runs on the GPU only (--device gpu)", "gpu-only method on the CPU");
  expect_clean_failure(
      run_cli("bench proc:soup --methods gpu-stack-aila --kinds primary --width 8 --height 8 --repeat 1", dir),
      "runs on the GPU only", "gpu-only method in a CPU bench");
  expect_clean_failure(run_cli("bench proc:soup --warp-model --warp-tile 8x8 --width 8 --height 8", dir),
                       "--warp-tile", "a warp tile of 64 lanes");
  RunResult r = run_cli(fmt::format("trace --scene proc:soup --rays {} --method all --repeat 1 --stats {}", q(good),
                                    q(dir / "all.json")),
                        dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.find("gpu-stack-aila"), std::string::npos) << r.out;
  r = run_cli(fmt::format("bench proc:soup --methods stack-dist,gpu-stack-aila,raycode-geo --kinds primary,inside "
                          "--width 16 --height 8 --repeat 1 --threads-list 1 --warp-model --json {}",
                          q(dir / "warp.json")),
              dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json b = nlohmann::json::parse(slurp(dir / "warp.json"));
  ASSERT_EQ(b["warp_model"].size(), 6u);  // 2 kinds x 3 methods
  for (const auto& row : b["results"]) EXPECT_NE(row["method"], "gpu-stack-aila");
  for (const auto& w : b["warp_model"]) {
    EXPECT_GT(w["simd_efficiency"].get<double>(), 0.0);
    EXPECT_LE(w["simd_efficiency"].get<double>(), 1.0);
    EXPECT_EQ(w["order"], w["kind"] == "primary" ? "tiles 8x4" : "launch");
    EXPECT_EQ(w["stack"].is_null(), w["method"] == "raycode-geo") << w.dump();
    if (w["method"] == "gpu-stack-aila") {
      EXPECT_EQ(w["node_bytes"], 64);
    }
  }
}

// --isa picks the wide methods' instruction set: the stats name it, an unknown one or one this
// CPU lacks fails in one line before any work.
TEST(Cli, WideIsaOption) {
  const fs::path dir = test::temp_dir("cli_wide_isa");
  expect_clean_failure(run_cli("bench proc:soup --methods wide8-raycode --isa sse9 --width 8 --height 8", dir),
                       "unknown wide isa 'sse9'", "an unknown isa");
  for (const char* isa : {"avx2", "avx512"}) {
    if (wide_isa_available(parse_wide_isa(isa))) continue;
    expect_clean_failure(
        run_cli(fmt::format("bench proc:soup --methods wide8-raycode --isa {} --width 8 --height 8", isa), dir),
        "lacks it", "an isa this CPU lacks");
  }
  const RunResult r = run_cli(fmt::format("bench proc:soup --methods stack-dist,wide8-raycode,wide4-stack --isa scalar "
                                          "--kinds primary --width 16 --height 8 --repeat 1 --threads-list 1 "
                                          "--no-embree --json {}",
                                          q(dir / "isa.json")),
                              dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json b = nlohmann::json::parse(slurp(dir / "isa.json"));
  ASSERT_EQ(b["results"].size(), 3u);
  for (const auto& row : b["results"]) {
    const bool wide = row["method"] != "stack-dist";
    EXPECT_EQ(row["isa"].is_null(), !wide) << row.dump();
    if (wide) {
      EXPECT_EQ(row["isa"], "scalar");
      EXPECT_GT(row["triangle_bytes"].get<uint64_t>(), 0u);
      EXPECT_GE(row["collapse_ms"].get<double>(), 0.0);
    }
  }
}
