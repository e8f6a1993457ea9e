// The CLI's options: every value is range-checked as the command line is parsed, every error
// (parse errors included) is one "raycode: error:" line and exit 1, outputs are checked before
// the work, `rays` refuses what `trace` would, and thread counts past the cores are capped.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "raycode/npy.hpp"
#include "support.hpp"

using namespace raycode;
using test::expect_clean_failure;
using test::q;
using test::run_cli;
using test::slurp;
namespace fs = std::filesystem;

namespace {

// expect_clean_failure with exit code 1 exactly, and no work done (nothing on stdout).
void expect_refused(const test::RunResult& r, const std::string& word, const std::string& what) {
  expect_clean_failure(r, word, what);
  EXPECT_EQ(r.rc, 1) << what;
  EXPECT_TRUE(r.out.empty()) << what << ": work before the error: " << r.out;
}

}  // namespace

TEST(CliOptions, NumbersAreRangeChecked) {
  const fs::path dir = test::temp_dir("cli_opt_numbers");
  const std::string trace =
      fmt::format("trace --scene proc:soup:200 --rays {} ", q(test::small_rays_file(dir)));
  // Seeds: no sign, no exponent, no wrap-around to 2^64 - 1.
  for (const char* seed : {"-1", "18446744073709551616", "1e23", "1.5", "0x10", "''", "' 1'"})
    expect_refused(run_cli(trace + "--seed " + seed, dir), "--seed", std::string("--seed ") + seed);
  EXPECT_EQ(run_cli(trace + "--repeat 1 --seed 18446744073709551615", dir).rc, 0);
  expect_refused(run_cli("info proc:soup:200 --repeat 0", dir), "--repeat", "info --repeat 0");
  expect_refused(run_cli(trace + "--repeat 0", dir), "--repeat", "trace --repeat 0");
  expect_refused(run_cli("bench proc:soup:200 --repeat -3", dir), "--repeat", "bench --repeat -3");
  expect_refused(run_cli("rays --width 0 --out x.npy", dir), "--width", "rays --width 0");
  expect_refused(run_cli("rays --height 4294967296 --out x.npy", dir), "--height",
                 "rays --height 2^32");
  expect_refused(run_cli("rays --spp 0 --out x.npy", dir), "--spp", "rays --spp 0");
  expect_refused(run_cli("bench --width -1", dir), "--width", "bench --width -1");
  expect_refused(run_cli("render --ao-samples 1e3 --out x.png", dir), "--ao-samples",
                 "render --ao-samples 1e3");
  for (const char* fov : {"0", "180", "nan", "inf", "-5", "60deg"})
    expect_refused(run_cli(fmt::format("rays --fov {} --out x.npy", fov), dir), "--fov",
                   std::string("--fov ") + fov);
  for (const char* d : {"0", "-1", "inf", "nan"})
    expect_refused(run_cli(fmt::format("rays --kind ao --ao-distance {} --out x.npy", d), dir),
                   "--ao-distance", std::string("--ao-distance ") + d);
  expect_refused(run_cli("render --heat box_tests --scale-max nan --out x.png", dir), "--scale-max",
                 "--scale-max nan");
  EXPECT_FALSE(fs::exists(dir / "x.npy"));
}

TEST(CliOptions, ParseErrorsExitOne) {
  const fs::path dir = test::temp_dir("cli_opt_parse");
  for (const char* args : {"trace", "trace --rays", "info --no-such-option", "info a b",
                           "rays --out", "bench --width", "nonsense", "", "info --repeat=x"})
    expect_refused(run_cli(args, dir), "", std::string("`raycode ") + args + "`");
  EXPECT_EQ(run_cli("--help", dir).rc, 0);
  EXPECT_EQ(run_cli("trace --help", dir).rc, 0);
}

TEST(CliOptions, EmptyFileNamesAreRefused) {
  const fs::path dir = test::temp_dir("cli_opt_empty");
  const std::string trace =
      fmt::format("trace --scene proc:soup:200 --rays {} ", q(test::small_rays_file(dir)));
  expect_refused(run_cli(trace + "--out ''", dir), "--out", "trace --out ''");
  expect_refused(run_cli(trace + "--stats ''", dir), "--stats", "trace --stats ''");
  expect_refused(run_cli("trace --rays ''", dir), "--rays", "trace --rays ''");
  expect_refused(run_cli("rays proc:soup:200 --out ''", dir), "--out", "rays --out ''");
  expect_refused(run_cli("info proc:soup:200 --json ''", dir), "--json", "info --json ''");
  expect_refused(run_cli("bench proc:soup:200 --json ''", dir), "--json", "bench --json ''");
  expect_refused(run_cli("report --out ''", dir), "--out", "report --out ''");
  expect_refused(run_cli("info ''", dir), "scene", "info ''");
}

TEST(CliOptions, OutputFoldersAreCheckedBeforeTheWork) {
  const fs::path dir = test::temp_dir("cli_opt_folders");
  const std::string missing = q(dir / "absent" / "x.json");
  expect_refused(run_cli("info proc:soup:200 --json " + missing, dir), "no folder", "info --json");
  expect_refused(
      run_cli("bench proc:soup:200 --kinds primary --width 8 --height 8 --json " + missing, dir),
      "no folder", "bench --json");
  expect_refused(run_cli("rays proc:soup:200 --out " + q(dir / "absent" / "r.npy"), dir),
                 "no folder", "rays --out");
  expect_refused(run_cli("render proc:soup:200 --out " + q(dir / "absent" / "i.png"), dir),
                 "no folder", "render --out");
}

TEST(CliOptions, RaysRefusesWhatTraceWouldRefuse) {
  const fs::path dir = test::temp_dir("cli_opt_rays_trace");
  const fs::path out = dir / "r.npy";
  // An AO distance shorter than the offset of the secondary origins: tmin > tmax.
  const test::RunResult ao = run_cli(
      fmt::format("rays proc:soup:200 --kind ao --ao-distance 1e-30 --width 8 --height 8 --out {}",
                  q(out)),
      dir);
  expect_clean_failure(ao, "tmin > tmax", "ao rays of length 1e-30");
  // Origins past the traceable range (±2^61).
  const test::RunResult far = run_cli(
      fmt::format(
          "rays proc:soup:200 --kind inside --origin 1e19,0,0 --width 8 --height 8 --out {}",
          q(out)),
      dir);
  expect_clean_failure(far, "2^61", "inside rays from 1e19");
  EXPECT_FALSE(fs::exists(out)) << "rays wrote a set that trace refuses";
}

TEST(CliOptions, ThreadsPastTheCoresAreCapped) {
  const fs::path dir = test::temp_dir("cli_opt_threads");
  const std::string trace =
      fmt::format("trace --scene proc:soup:200 --rays {} --repeat 1 ", q(test::small_rays_file(dir)));
  ASSERT_EQ(run_cli(trace + "--stats " + q(dir / "all.json"), dir).rc, 0);
  const uint64_t cores = nlohmann::json::parse(slurp(dir / "all.json"))["threads"];
  const test::RunResult r = run_cli(trace + "--threads 4096 --stats " + q(dir / "many.json"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err,
            fmt::format("raycode: note: --threads 4096: capped at the {} cores of this machine\n",
                        cores));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "many.json"))["threads"], cores)
      << "the threads that ran";
  // bench: one note for the list, each count timed once.
  const test::RunResult b = run_cli(fmt::format("bench proc:soup:200 --methods stack-dist --kinds "
                                                "primary --width 8 --height 8 --repeat 1 "
                                                "--no-embree --threads-list 1,4096,8192 --json {}",
                                                q(dir / "bench.json")),
                                    dir);
  ASSERT_EQ(b.rc, 0) << b.err;
  EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << b.err;
  const nlohmann::json threads = nlohmann::json::parse(slurp(dir / "bench.json"))["threads"];
  EXPECT_EQ(threads, cores == 1 ? nlohmann::json({1}) : nlohmann::json({1, cores}));
}
