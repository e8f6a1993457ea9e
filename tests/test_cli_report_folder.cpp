// The folder of `raycode report` changes as a whole: a run builds a staging folder beside it and
// swaps it in at the end, so an interrupted run leaves the old report as it was; the user's own
// files in the folder are kept; a folder that is not a report is refused; scenes whose names
// map to one file stem get pictures of their own. The page is drawn by a stub raycode.report
// (it only writes index.html and plots/): raycode.report itself is tested in tests/python.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "cli_run.hpp"
#include "support.hpp"

using namespace raycode;
using test::kTriangleObj;
using test::q;
using test::slurp;
namespace fs = std::filesystem;

namespace {

struct ReportSetup {
  fs::path dir, stub;
  explicit ReportSetup(const std::string& name) : dir(test::temp_dir(name)), stub(dir / "stub") {
    fs::create_directories(stub / "raycode" / "report");
    std::ofstream(stub / "raycode" / "__init__.py") << "";
    std::ofstream(stub / "raycode" / "report" / "__init__.py") << "";
    std::ofstream(stub / "raycode" / "report" / "__main__.py")
        << "import json, os, sys\n"
           "d = sys.argv[1]\n"
           "json.load(open(os.path.join(d, 'results.json')))\n"
           "os.makedirs(os.path.join(d, 'plots'), exist_ok=True)\n"
           "open(os.path.join(d, 'index.html'), 'w').write('<html>stub</html>')\n";
  }
  // The environment that runs the report with the stub page.
  std::string env() const {
    return fmt::format("env PYTHONPATH={} RAYCODE_PYTHON=python3 RAYCODE_CACHE=off", q(stub));
  }
  std::string command(const std::string& args) const {
    return fmt::format("{} '{}' report --quick {}", env(), RAYCODE_CLI_PATH, args);
  }
  test::RunResult run(const std::string& args) const {
    return test::run_cli("report --quick " + args, dir, env());
  }
};

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> s;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    s.insert(e.path().filename().string());
  return s;
}

}  // namespace

TEST(CliReportFolder, ScenesOfOneFileStemGetTheirOwnPictures) {
  const ReportSetup s("cli_report_stems");
  std::ofstream(s.dir / "a b.obj") << kTriangleObj;
  std::ofstream(s.dir / "a_b.obj") << kTriangleObj;
  const fs::path out = s.dir / "rep";
  const test::RunResult r =
      s.run(fmt::format("--scene {} --scene {} --builder sah --methods stack-dist --out {}",
                        q(s.dir / "a b.obj"), q(s.dir / "a_b.obj"), q(out)));
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "results.json"));
  std::set<std::string> images;
  for (const nlohmann::json& scene : j["scenes"])
    for (const nlohmann::json& b : scene["builders"]) {
      images.insert(b["shaded_image"].get<std::string>());
      for (const auto& [m, f] : b["heat"]["images"].items()) images.insert(f.get<std::string>());
    }
  EXPECT_EQ(images.size(), 4u) << "two scenes wrote the same picture files";
  for (const std::string& f : images) EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_EQ(names_in(out / "img").size(), 4u);
}

TEST(CliReportFolder, TheFolderIsReplacedWholeAndTheUsersFilesKept) {
  const ReportSetup s("cli_report_whole");
  const fs::path out = s.dir / "rep";
  const std::string args =
      fmt::format("--scene proc:soup:200 --builder sah --methods stack-dist --out {}", q(out));
  ASSERT_EQ(s.run(args).rc, 0);
  std::ofstream(out / "notes.txt") << "mine";
  std::ofstream(out / "img" / "stale.png") << "an old picture";
  ASSERT_EQ(s.run(args).rc, 0);
  EXPECT_EQ(slurp(out / "notes.txt"), "mine");
  EXPECT_FALSE(fs::exists(out / "img" / "stale.png")) << "an old picture beside the new page";
  EXPECT_TRUE(fs::exists(out / "index.html"));
  for (const std::string& n : names_in(s.dir))
    EXPECT_EQ(n.find(".tmp-"), std::string::npos) << "staging folder left: " << n;
  // A scene in what the swap replaces is refused; one among the user's files is read and kept.
  std::ofstream(out / "img" / "scene.obj") << kTriangleObj;
  test::expect_clean_failure(
      s.run(fmt::format("--scene {} --out {}", q(out / "img" / "scene.obj"), q(out))),
      "lies in the report", "a scene inside img/");
  std::ofstream(out / "scene.obj") << kTriangleObj;
  ASSERT_EQ(s.run(fmt::format("--scene {} --builder sah --methods stack-dist --out {}",
                              q(out / "scene.obj"), q(out)))
                .rc,
            0);
  EXPECT_EQ(slurp(out / "scene.obj"), kTriangleObj);
  // A folder that holds anything but a report is not taken over.
  fs::create_directory(s.dir / "mine");
  std::ofstream(s.dir / "mine" / "keep.txt") << "x";
  test::expect_clean_failure(
      s.run(fmt::format("--scene proc:soup:200 --out {}", q(s.dir / "mine"))),
      "neither empty nor a report", "a folder of other files");
  EXPECT_EQ(names_in(s.dir / "mine"), std::set<std::string>{"keep.txt"});
}

// SIGTERM in the middle of a run: the old report is untouched, and the staging folder of the
// dead run goes at the next run.
TEST(CliReportFolder, AnInterruptedRunLeavesTheOldReport) {
  const ReportSetup s("cli_report_interrupt");
  const fs::path out = s.dir / "rep";
  ASSERT_EQ(s.run(fmt::format("--scene proc:soup:200 --builder sah --methods stack-dist --out {}",
                              q(out)))
                .rc,
            0);
  const std::set<std::string> old_images = names_in(out / "img");
  const std::string old_results = slurp(out / "results.json");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd =
        "exec " + s.command(fmt::format(
                      "--scene proc:atrium --builder sah,sbvh --out {} >/dev/null 2>&1", q(out)));
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until the new run has a staging folder, then stop it.
  const auto staging = [&] {
    for (const std::string& n : names_in(s.dir))
      if (n.rfind("rep.tmp-", 0) == 0) return true;
    return false;
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (!staging() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(staging());
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  EXPECT_EQ(names_in(out / "img"), old_images);
  EXPECT_EQ(slurp(out / "results.json"), old_results);
  ASSERT_EQ(s.run(fmt::format("--scene proc:soup:200 --builder sah --methods stack-dist --out {}",
                              q(out)))
                .rc,
            0);
  EXPECT_FALSE(staging()) << "the dead run's staging folder is still there";
}
