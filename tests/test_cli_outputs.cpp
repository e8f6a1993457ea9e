// The CLI's outputs (file_io.hpp): a symlink is followed and its target written, a device or FIFO
// is written through and never replaced, an output that is an input or another output is
// refused before any work (by file identity, whatever the spelling), names up to NAME_MAX work,
// and SIGINT / SIGTERM leave no temporary files.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "cli_run.hpp"
#include "raycode/npy.hpp"
#include "support.hpp"

using namespace raycode;
using test::expect_clean_failure;
using test::kTriangleObj;
using test::q;
using test::run_cli;
using test::slurp;
namespace fs = std::filesystem;

namespace {

// A small rays file and the start of a trace command on it.
struct TraceSetup {
  fs::path dir, rays;
  std::string trace;
  explicit TraceSetup(const std::string& name)
      : dir(test::temp_dir(name)), rays(test::small_rays_file(dir)) {
    trace = fmt::format("trace --scene proc:soup:200 --rays {} --repeat 1 ", q(rays));
  }
};

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> v;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos)
      v.push_back(e.path().filename().string());
  return v;
}

}  // namespace

TEST(CliOutputs, SymlinkIsFollowedToItsTarget) {
  const TraceSetup t("cli_out_symlink");
  const fs::path target = t.dir / "target.json", link = t.dir / "link.json";
  std::ofstream(target) << "old";
  fs::create_symlink("target.json", link);
  const test::RunResult r = run_cli(t.trace + "--stats " + q(link), t.dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(link)) << "the link was replaced by a file";
  EXPECT_NE(slurp(target).find("\"method\""), std::string::npos) << "the target was not written";
  // A dangling link: the file is made where it points.
  const fs::path dangling = t.dir / "dangling.npy";
  fs::create_symlink("made.npy", dangling);
  ASSERT_EQ(run_cli(t.trace + "--out " + q(dangling), t.dir).rc, 0);
  EXPECT_TRUE(fs::is_symlink(dangling));
  EXPECT_EQ(read_hits_npy(t.dir / "made.npy").size(), 64u);
  EXPECT_TRUE(temporaries(t.dir).empty());
}

TEST(CliOutputs, DevicesAndFifosAreWrittenThroughNeverReplaced) {
  const TraceSetup t("cli_out_devices");
  struct stat before {
  }, after{};
  ASSERT_EQ(::stat("/dev/null", &before), 0);
  const test::RunResult r = run_cli(t.trace + "--out /dev/null --stats /dev/null", t.dir);
  EXPECT_EQ(r.rc, 0) << r.err;  // one device may take several outputs
  ASSERT_EQ(::stat("/dev/null", &after), 0);
  EXPECT_TRUE(S_ISCHR(after.st_mode)) << "/dev/null is no longer a device";
  EXPECT_EQ(before.st_ino, after.st_ino);
  // A FIFO gets the bytes, and stays a FIFO.
  const fs::path fifo = t.dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo); });
  const test::RunResult rf = run_cli(t.trace + "--stats " + q(fifo), t.dir);
  reader.join();
  EXPECT_EQ(rf.rc, 0) << rf.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_NE(got.find("\"method\""), std::string::npos) << got;
  // What is neither: a folder.
  expect_clean_failure(run_cli(t.trace + "--stats " + q(t.dir), t.dir), "is a folder", "a folder");
}

TEST(CliOutputs, AnOutputThatIsAnInputIsRefused) {
  const TraceSetup t("cli_out_input");
  const std::string rays_bytes = slurp(t.rays);
  fs::create_hard_link(t.rays, t.dir / "hard.npy");
  fs::create_symlink("r.npy", t.dir / "soft.npy");
  for (const fs::path& out :
       {t.rays, t.dir / "hard.npy", t.dir / "soft.npy", t.dir / "." / "r.npy"}) {
    const test::RunResult r = run_cli(t.trace + "--out " + q(out), t.dir);
    expect_clean_failure(r, "input --rays", "--out = --rays as " + out.string());
    EXPECT_TRUE(r.out.empty()) << "work before the check: " << r.out;
  }
  EXPECT_EQ(slurp(t.rays), rays_bytes) << "the rays were overwritten";
  // The scene file as --stats, --json or rays' --out.
  const fs::path obj = t.dir / "tri.obj";
  std::ofstream(obj) << kTriangleObj;
  const std::string obj_q = q(obj);
  expect_clean_failure(
      run_cli(fmt::format("trace --scene {} --rays {} --stats {}", obj_q, q(t.rays), obj_q), t.dir),
      "input --scene", "--stats = --scene");
  expect_clean_failure(run_cli(fmt::format("info {} --json {}", obj_q, obj_q), t.dir),
                       "input scene", "info --json = scene");
  expect_clean_failure(run_cli(fmt::format("bench {} --json {}", obj_q, obj_q), t.dir),
                       "input scene", "bench --json = scene");
  expect_clean_failure(run_cli(fmt::format("rays {} --out {}", obj_q, obj_q), t.dir), "input scene",
                       "rays --out = scene");
  EXPECT_EQ(slurp(obj), kTriangleObj) << "the scene was overwritten";
}

TEST(CliOutputs, TwoOutputsThatAreOneFileAreRefused) {
  const TraceSetup t("cli_out_twice");
  std::ofstream(t.dir / "h.npy") << "x";
  fs::create_hard_link(t.dir / "h.npy", t.dir / "h2.npy");
  fs::create_symlink("new.json", t.dir / "to-new.json");
  const std::pair<fs::path, fs::path> pairs[] = {{t.dir / "h.npy", t.dir / "h2.npy"},
                                                 {t.dir / "new.json", t.dir / "to-new.json"},
                                                 {t.dir / "n.npy", t.dir / "sub" / ".." / "n.npy"}};
  fs::create_directory(t.dir / "sub");
  for (const auto& [a, b] : pairs) {
    const test::RunResult r =
        run_cli(t.trace + fmt::format("--out {} --stats {}", q(a), q(b)), t.dir);
    expect_clean_failure(r, "the same file", a.string() + " and " + b.string());
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_FALSE(fs::exists(t.dir / "new.json"));
  EXPECT_FALSE(fs::exists(t.dir / "n.npy"));
}

TEST(CliOutputs, NamesUpToNameMaxWork) {
  const TraceSetup t("cli_out_long");
  // NAME_MAX bytes with the extension: the temporary name must still fit.
  const std::string longest = std::string(NAME_MAX - 4, 'a') + ".npy";
  const test::RunResult r = run_cli(t.trace + "--out " + q(t.dir / longest), t.dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(read_hits_npy(t.dir / longest).size(), 64u);
  // One byte more is refused before the work.
  const test::RunResult r2 = run_cli(t.trace + "--out " + q(t.dir / ("b" + longest)), t.dir);
  expect_clean_failure(r2, "too long", "a name past NAME_MAX");
  EXPECT_TRUE(r2.out.empty()) << r2.out;
  EXPECT_TRUE(temporaries(t.dir).empty());
}

TEST(CliOutputs, ReplacingAFileKeepsItsPermissions) {
  const TraceSetup t("cli_out_mode");
  const fs::path stats = t.dir / "s.json";
  std::ofstream(stats) << "old";
  fs::permissions(stats, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  ASSERT_EQ(run_cli(t.trace + "--stats " + q(stats), t.dir).rc, 0);
  EXPECT_EQ(fs::status(stats).permissions(),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
}

// SIGINT and SIGTERM while a multi-method trace holds written but uncommitted outputs: the
// process ends by the signal and leaves no temporary file.
TEST(CliOutputs, SignalsLeaveNoTemporaryFiles) {
  for (int sig : {SIGINT, SIGTERM}) {
    const fs::path dir = test::temp_dir(fmt::format("cli_out_signal_{}", sig));
    const fs::path rays = dir / "r.npy";
    ASSERT_EQ(
        run_cli(fmt::format("rays proc:atrium:100000 --width 128 --height 128 --out {}", q(rays)),
                dir)
            .rc,
        0);
    // stack-dist is done at once and its hits wait under a temporary name while brute runs.
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string r = rays.string(), h = (dir / "h.npy").string(),
                        s = (dir / "s.json").string();
      std::freopen("/dev/null", "w", stdout);
      ::execl(RAYCODE_CLI_PATH, "raycode", "trace", "--scene", "proc:atrium:100000", "--rays",
              r.c_str(), "--method", "stack-dist,brute", "--repeat", "3", "--out", h.c_str(),
              "--stats", s.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const auto t0 = std::chrono::steady_clock::now();
    while (temporaries(dir).empty() &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const bool pending = !temporaries(dir).empty();
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(pending) << "no temporary file appeared";
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
    const std::vector<std::string> left = temporaries(dir);
    EXPECT_TRUE(left.empty()) << left.front();
    EXPECT_FALSE(fs::exists(dir / "s.json"));
  }
}
