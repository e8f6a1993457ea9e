// raycode query closest / hits (cli/cmd_query.cpp): the files they write hold what the library
// computes, and bad input (NaN points, wrong shapes, no points, unknown methods) is one clear
// error line with a non-zero exit.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "raycode/file_io.hpp"
#include "raycode/npy.hpp"
#include "raycode/query.hpp"
#include "support.hpp"

using namespace raycode;
using test::expect_clean_failure;
using test::q;
using test::run_cli;
using test::slurp;
namespace fs = std::filesystem;

namespace {

void write_points(const fs::path& p, const std::vector<Vec3f>& pts, uint64_t cols = 3) {
  const std::string head = npy_header_v1(kRaysDescr, false, {pts.size() * 3 / cols, cols});
  write_file_atomic(p, {head, {reinterpret_cast<const char*>(pts.data()), pts.size() * 12}});
}

// The data rows of a .npy file raycode wrote (a v1.0 header).
template <class T>
std::vector<T> npy_rows(const fs::path& p) {
  const std::string bytes = slurp(p);
  const NpyHeader h = parse_npy_header(bytes, p.string());
  std::vector<T> v((bytes.size() - h.data_offset) / sizeof(T));
  std::memcpy(v.data(), bytes.data() + h.data_offset, v.size() * sizeof(T));
  return v;
}

TEST(CliQuery, ClosestWritesTheLibrarysAnswerForEveryMethod) {
  const fs::path dir = test::temp_dir("cli-query-closest");
  const std::vector<Vec3f> pts{{0, 1, 0}, {3, 2, 1}, {-5, 0.5f, 2}, {0.1f, 0.2f, 9}};
  write_points(dir / "p.npy", pts);
  const Scene s = load_scene("proc:soup:300");
  const Accel a = build_accel(s, Builder::Sah);
  std::vector<ClosestPoint> want(pts.size());
  closest_points(a, pts, want, {});
  for (const char* m : {"auto", "closest-stack", "closest-trail"}) {
    const test::RunResult r = run_cli(
        fmt::format("query closest --scene proc:soup:300 --points {} --method {} --repeat 1 "
                    "--count --out {} --stats {}",
                    q(dir / "p.npy"), m, q(dir / "c.npy"), q(dir / "s.json")),
        dir);
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::vector<ClosestPoint> got = npy_rows<ClosestPoint>(dir / "c.npy");
    ASSERT_EQ(got.size(), pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      EXPECT_EQ(got[i].prim, want[i].prim) << m;
      EXPECT_EQ(got[i].d2, want[i].d2) << m;
    }
    const auto j = nlohmann::json::parse(slurp(dir / "s.json"));
    EXPECT_GT(j["counters"]["box_tests"].get<double>(), 0.0) << m;
    EXPECT_EQ(j["points"], pts.size());
  }
  // Both methods in one run: interleaved rounds, a JSON array, the ratio.
  const test::RunResult r =
      run_cli("query closest --scene proc:soup:300 --random 500 --method all --repeat 1 --stats " +
                  q(dir / "all.json"),
              dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(dir / "all.json"));
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[1]["method"], "closest-trail");
  EXPECT_GT(j[1]["seconds_ratio_to_first"].get<double>(), 0.0);
}

TEST(CliQuery, HitsWritesEveryHitAndTheCounts) {
  const fs::path dir = test::temp_dir("cli-query-hits");
  const fs::path rays = test::small_rays_file(dir);
  const test::RunResult r =
      run_cli(fmt::format("query hits --scene proc:atrium:2000 --rays {} --repeat 1 --out {} "
                          "--counts {}",
                          q(rays), q(dir / "h.npy"), q(dir / "n.npy")),
              dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const Accel a = build_accel(load_scene("proc:atrium:2000"), Builder::Sah);
  const HitList want = list_hits(a, read_rays_npy(rays), {});
  EXPECT_EQ(npy_rows<uint32_t>(dir / "n.npy"), want.counts);
  const std::vector<Hit> got = read_hits_npy(dir / "h.npy");
  ASSERT_EQ(got.size(), want.hits.size());
  EXPECT_GT(got.size(), 0u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].prim, want.hits[i].prim);
}

TEST(CliQuery, BadInputIsOneClearError) {
  const fs::path dir = test::temp_dir("cli-query-bad");
  write_points(dir / "nan.npy", {{0, 0, 0}, {NAN, 0, 0}});
  write_points(dir / "wide.npy", {{0, 0, 0}, {1, 1, 1}}, 6);
  const fs::path rays = test::small_rays_file(dir);
  const std::string closest = "query closest --scene proc:soup:200 --repeat 1 ";
  expect_clean_failure(run_cli(closest + "--points " + q(dir / "nan.npy"), dir), "point 1",
                       "NaN point");
  expect_clean_failure(run_cli(closest + "--points " + q(dir / "wide.npy"), dir), "(N, 3)",
                       "wrong shape");
  expect_clean_failure(run_cli(closest + "--points " + q(rays), dir), "(N, 3)", "a rays file");
  expect_clean_failure(run_cli(closest, dir), "--points or --random", "no points");
  expect_clean_failure(run_cli(closest + "--random 5 --method closest-nope", dir), "closest-nope",
                       "unknown method");
  expect_clean_failure(
      run_cli("query hits --scene proc:soup:200 --method dist-trail --rays " + q(rays), dir),
      "no all-hits query", "method without all hits");
  expect_clean_failure(
      run_cli("query hits --scene proc:soup:200 --rays " + q(dir / "nan.npy"), dir), "(N, 8)",
      "points as rays");
  expect_clean_failure(run_cli("query", dir), "", "no query named");
}

}  // namespace
