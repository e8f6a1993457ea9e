#pragma once
// The parts of `raycode report` (docs/report.md): cmd_report.cpp checks the inputs and writes
// results.json, report_scene.cpp runs the counting experiments of one scene × builder,
// report_speed.cpp times every builder × method of a scene (and Embree) in interleaved rounds,
// report_page.cpp has Python's raycode.report draw the page, report_folder.cpp swaps the folder
// into place.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "raycode/accel.hpp"
#include "raycode/raygen.hpp"
#include "raycode/scene.hpp"

namespace raycode::cli {

// The sizes of a run; --quick keeps the whole default study under five minutes on two cores.
// rounds: the interleaved timing rounds of the speed section (at least 5, so that every speed
// ratio has 5 pairs for its interval).
struct ReportSizes {
  uint32_t dir_side, outside_width, outside_height, inside_rays, speed_width, speed_height;
  uint32_t picture_width, picture_height, ao_samples, rounds;
};
inline constexpr ReportSizes kQuickSizes{32, 160, 120, 8192, 160, 120, 240, 180, 8, 5};
inline constexpr ReportSizes kFullSizes{64, 320, 240, 32768, 320, 240, 480, 360, 16, 7};
inline constexpr uint32_t kSphereDirs = 64;  // plus the 8 octant diagonals

struct ReportScene {
  std::string spec;
  Scene scene;
  std::vector<std::pair<std::string, Vec3f>> inside;  // label, origin
  std::optional<Camera> picture;  // chosen with the first builder's accel when not given
  std::string picture_choice = "given";
};

// A name usable in a file name: letters, digits, '-' and '_' kept, anything else '_'. Scenes
// are told apart by it (cmd_report numbers a scene whose stem an earlier one has).
std::string file_stem(const std::string& name);

// The --out folder, changed as a whole. The constructor checks it before any work: a new
// folder (its parents are created), an empty one or one that holds a report (results.json);
// it also removes the staging folders of dead runs. start() makes the staging folder beside it
// (DIR.tmp-PID-N, with img/), which the run writes; commit() moves the entries of DIR that are
// not the report's into it and swaps it for DIR in one rename (renameat2 RENAME_EXCHANGE). The
// destructor removes the staging folder (or, after commit, the old report).
class ReportFolder {
 public:
  explicit ReportFolder(const std::string& out);
  ReportFolder(const ReportFolder&) = delete;
  ReportFolder& operator=(const ReportFolder&) = delete;
  ~ReportFolder();
  // Error when a scene file lies in what the swap replaces (DIR's results.json, img/, ...).
  void check_input(const std::string& file) const;
  void start();
  const std::filesystem::path& staging() const { return staging_; }
  void commit();

 private:
  std::string named_;
  std::filesystem::path dir_, staging_;
  bool existed_ = false;
};

nlohmann::json vec_json(Vec3f v);
nlohmann::json camera_json(const Camera& c);
// A camera outside the scene: on the line from the centre along (1, 0.7, 0.8), far enough that
// the bounding sphere fills the vertical field of view.
Camera outside_camera(const Box3f& b);

// Every counting experiment of one scene × builder (direction, outside vs inside, pictures, and
// the warp model when asked) as its results.json object; chooses in.picture when it is not set.
// The speed figures are added by measure_speed.
nlohmann::json run_scene_builder(ReportScene& in, const Accel& accel,
                                 const std::vector<Method>& methods, const ReportSizes& z,
                                 const std::string& out_dir, uint64_t seed, bool warp);

// Whether this build has the Embree peer; when not, why.
bool report_has_embree(std::string* why);

// The speed section of one scene: primary and diffuse rays of the picture camera, timed for
// every builder × method and for Embree (default build) in z.rounds interleaved rounds at one
// thread and all. Returns the scene's "speed" object and adds "rays_per_s" (rays / median time,
// and the GPU's rate when gpu_why is empty) to each builder's per-method objects.
nlohmann::json measure_speed(const ReportScene& in,
                             const std::vector<std::pair<Builder, const Accel*>>& accels,
                             const std::vector<Method>& methods, const ReportSizes& z,
                             uint64_t seed, const std::string& gpu_why,
                             std::vector<nlohmann::json*> builder_json);

// The Python that draws the page: $RAYCODE_PYTHON, else python3 on PATH. check_report_python
// throws Error naming the fix unless it can import raycode.report; run_report_page runs
// `python -m raycode.report DIR` and throws Error when it fails.
std::string report_python();
void check_report_python(const std::string& python);
void run_report_page(const std::string& python, const std::string& dir);

}  // namespace raycode::cli
