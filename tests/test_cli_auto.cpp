// --method auto on the command line: trace and bench record the method it chose
// ("method_requested": "auto"), trace the same hits as that method named, and shadow rays run
// any-hit, Embree's rows too.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "raycode/npy.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"

using namespace raycode;
using namespace raycode::test;
namespace fs = std::filesystem;

TEST(CliAuto, BenchShadowRaysRunAnyHit) {
  const fs::path dir = test::temp_dir("cli_auto_bench");
  RunResult r;
  r = run_cli(fmt::format("bench proc:soup --kinds shadow --width 16 --height 16 --repeat 1 --threads-list 1 "
                          "--json {}", q(dir / "shadow.json")), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json sh = nlohmann::json::parse(slurp(dir / "shadow.json"));
  size_t ours = 0;
  for (const auto& row : sh["results"]) {
    EXPECT_EQ(row["mode"], "any");
    if (row["builder"] == "embree") continue;
    ++ours;
    EXPECT_EQ(row["method"], std::string(method_id(choose_method(WideIsa::Auto).method)));
    EXPECT_EQ(row["method_requested"], "auto");
  }
  EXPECT_EQ(ours, 1u);
}

TEST(CliAuto, TraceRecordsTheChosenMethod) {
  const fs::path dir = test::temp_dir("cli_auto");
  const fs::path rays = dir / "rays.npy", hits = dir / "hits.npy", stats = dir / "stats.json";
  ASSERT_EQ(run_cli(fmt::format("rays proc:soup --kind primary --width 16 --height 16 --out {}", q(rays)), dir).rc, 0);
  RunResult r = run_cli(fmt::format("trace --scene proc:soup --rays {} --repeat 1 --out {} --stats {}", q(rays),
                                    q(hits), q(stats)), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const Method chosen = choose_method(WideIsa::Auto).method;
  const nlohmann::json j = nlohmann::json::parse(slurp(stats));
  EXPECT_EQ(j["method"], std::string(method_id(chosen)));
  EXPECT_EQ(j["method_requested"], "auto");
  EXPECT_NE(r.out.find("(auto)"), std::string::npos) << r.out;
  // The same hits as the chosen method named.
  const fs::path named = dir / "named.npy", named_stats = dir / "named.json";
  r = run_cli(fmt::format("trace --scene proc:soup --rays {} --repeat 1 --method {} --out {} --stats {}", q(rays),
                          method_id(chosen), q(named), q(named_stats)), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(raw(read_hits_npy(hits)), raw(read_hits_npy(named)));
  EXPECT_FALSE(nlohmann::json::parse(slurp(named_stats)).contains("method_requested"));
  // --isa scalar takes the scalar row.
  r = run_cli(fmt::format("trace --scene proc:soup --rays {} --repeat 1 --isa scalar --stats {}", q(rays), q(stats)),
              dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(stats))["method"],
            std::string(method_id(choose_method(WideIsa::Scalar).method)));
}

// A trace whose methods are all wide builds a tree cut at the wide leaves and says so in its
// stats; with a binary method among them the tree is whole; the wide hits are the same (SAH).
TEST(CliAuto, WideOnlyTraceCutsTheTreeAndSaysSo) {
  const fs::path dir = test::temp_dir("cli_cut");
  const fs::path rays = dir / "rays.npy";
  ASSERT_EQ(run_cli(fmt::format("rays proc:atrium --kind diffuse --width 32 --height 32 --out {}", q(rays)), dir).rc,
            0);
  const auto trace = [&](const std::string& methods, const std::string& tag) {
    const RunResult r = run_cli(fmt::format("trace --scene proc:atrium --rays {} --repeat 1 --method {} --out {} "
                                            "--stats {}",
                                            q(rays), methods, q(dir / (tag + ".npy")), q(dir / (tag + ".json"))),
                                dir);
    EXPECT_EQ(r.rc, 0) << r.err;
  };
  trace("wide8-stack", "cut");
  trace("wide8-stack,stack-dist", "whole");
  const nlohmann::json cut = nlohmann::json::parse(slurp(dir / "cut.json"));
  EXPECT_EQ(cut["tree_cut_at_wide_leaves"], true);
  const nlohmann::json whole = nlohmann::json::parse(slurp(dir / "whole.json"));
  ASSERT_TRUE(whole.is_array());
  for (const auto& row : whole) EXPECT_FALSE(row.contains("tree_cut_at_wide_leaves"));
  EXPECT_EQ(raw(read_hits_npy(dir / "cut.npy")), raw(read_hits_npy(dir / "whole.wide8-stack.npy")));
}
