// The evaluation of the head fit (thesis 6.2.1) in the workcell: real head scans stand on the
// table, the virtual Kinect v1 sees them from 45° above, and head::fit_head is scored against
// the mesh the simulator placed (`hemline head study`).
//
// Heads (../shared/data, or $HEMLINE_SHARED_DATA): "lee_perry_smith" (the Infinite-Realities
// scan with shoulders, CC BY 3.0, scaled by 0.0495 to a 15.5 cm wide cranium), "assistive_female"
// and "assistive_male" (Assistive Gym's metric base meshes, MIT). Each file has +y up and the
// face towards +z; the mesh's bounding-box bottom stands on the table (z = 0).
//
// Trial k: head heads[k / placements]; its seed draws the placement — position uniform in
// ±position_range_m (x and y) about the origin, yaw uniform in ±yaw_range_deg about the face
// looking at the camera (world +x; thesis: "±10 cm and ±20° as measured from the vertical plane
// along the viewing direction"). The Kinect (noise on) looks at (0, 0, camera_target_z_m) from
// camera_distance_m at camera_elevation_deg above the horizontal; noise seed = the trial's seed.
// The head's points: the largest connected region inside the box |x|, |y| ≤ 0.3 m,
// 0.02 ≤ z ≤ 0.7 m (the table plane is known: the simulation places it at z = 0).
//
// Scores, against the placed mesh (the thesis aligned its laser-scanned mesh by ICP; here the
// pose is known exactly, which removes ICP's error from the mesh RMSD):
//   rmsd_visible_mm  the fit's RMSD over the visible upper-head points (Fig. 6.4's end value)
//   rmsd_mesh_mm     RMSD of the mesh vertices above the fitted ellipsoid's uv-plane
//   nose_error_mm    the fitted P_nose to the mesh's nose tip (its frontmost vertex)
//   yaw_error_deg    the fitted ellipsoid's facing direction (v projected on the table) to the
//                    placed face's
// and a, b, c, α (the fitted v's elevation: the cylinder's α unless `full` turned the frame) per
// trial, whose SDs over a head's placements are the thesis's repeatability.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "hemline/core/mesh.hpp"
#include "hemline/head/fit.hpp"
#include "hemline/task/runner.hpp"

namespace hemline::task {

struct HeadModel {
  std::string name;
  std::filesystem::path file;
  double scale = 1.0;  ///< file units → metres
  /// The bottom of the area searched for the head (m above the table): above the shoulders of a
  /// bust (the thesis's "predefined area"; its styrofoam head stood on a narrow base)
  double region_z_min_m = 0.02;
};
/// The three heads, their files under `shared` (the shared data folder; empty: the scene files'
/// rule, $HEMLINE_SHARED_DATA else ../shared/data).
/// @throws InvalidArgument for an unknown name (naming the allowed ones).
HeadModel head_model(const std::string& name, const std::filesystem::path& shared = {});
std::vector<std::string> head_model_names();
/// The model's mesh in metres, turned to z up with the face towards +x, its bounding box's
/// bottom centre at the origin. @throws InvalidArgument naming the file when it cannot be read
///   (the shared data folder absent: say where it was looked for).
TriangleMesh load_head_mesh(const HeadModel& model);

struct HeadStudyOptions {
  std::vector<std::string> heads = head_model_names();
  std::filesystem::path shared_data;  ///< the shared data folder (empty: head_model's rule)
  int placements = 10;                ///< per head (thesis: 10)
  std::uint64_t first_seed = 10001;   ///< placement p of every head has seed first_seed + p
  double position_range_m = 0.10, yaw_range_deg = 20;
  double camera_distance_m = 1.0, camera_elevation_deg = 45;
  /// 2: a second Kinect at second_azimuth_deg (world z, 0 = the first's side, +x) sees the head
  /// too: the fit's landmarks come from the first view, its optimisation takes both views' upper
  /// head (fit_head's other_views; beyond the thesis: with fit.full or fit.fit_bc the back of the
  /// head then constrains b and c). The several-blobs test is made on the first view.
  int views = 1;
  double second_azimuth_deg = 150;
  head::HeadFitOptions fit;
  StudyOptions run;
  /// @throws InvalidArgument naming the first option out of range.
  void validate() const;
};

/// The settings record (every setting by name, the fit's options included).
std::string to_json(const HeadStudyOptions& o);
/// The fit's options by name (head::visit_fields) as a JSON object.
std::string to_json(const head::HeadFitOptions& o);
/// Sets the options a JSON object names (unknown names and wrong types are errors naming
/// `source` and the key), then validates them.
/// @throws InvalidArgument naming what is wrong; `o` is unchanged then.
void apply_json(head::HeadFitOptions& o, const std::string& json_object, const std::string& source);

/// A trial's view and fit: the head's points (its region), the fit, the placed mesh's nose tip.
struct HeadView {
  std::vector<Eigen::Vector3d> points;
  head::HeadFit fit;
  Eigen::Vector3d nose = Eigen::Vector3d::Zero();
  TriangleMesh mesh;                                    ///< as placed (world frame)
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< the Kinect's position
  double x_m = 0, y_m = 0, yaw = 0;                     ///< the placement (yaw in rad)
  double total_ms = 0;                                  ///< region + fit
};
/// The view of trial `seed`: its placement drawn from the seed (see above), Kinect noise seed =
/// `seed`.
HeadView head_view(const HeadStudyOptions& o, const std::string& head, std::uint64_t seed);
/// The view of the head placed at (x_m, y_m) turned by `yaw` (rad) about world z from facing the
/// camera (+x); Kinect noise seed = `seed`. @throws InvalidArgument for a non-finite placement.
HeadView head_view(const HeadStudyOptions& o, const std::string& head, double x_m, double y_m,
                   double yaw, std::uint64_t seed);

/// One trial as run by the study (exposed for `hemline head fit`'s tests and the Python twin):
/// its JSON record {head, seed, placement: {x_m, y_m, yaw_deg}, status, reason, ok, a_mm, b_mm,
/// c_mm, alpha_deg, yaw_error_deg, nose_error_mm, rmsd_visible_mm, rmsd_mesh_mm, points,
/// upper_points, ncc, symmetry_mm, confidence, rmsd_per_generation_mm: [...], ms: {symmetry,
/// nose, alpha, cmaes, total}}.
std::string run_head_trial(const HeadStudyOptions& o, const std::string& head, std::uint64_t seed);

/// Runs every trial on the runner (study "head fit"), creating options.run.dir if needed.
/// @throws InvalidArgument for invalid options, a head file that cannot be read (before any
///   trial runs) or a journal that cannot be joined (runner.hpp).
StudyRun run_head_study(const HeadStudyOptions& options);

/// Per head: trials, fits that succeeded, mean ± SD of the RMSDs, SD of α, a, b = c, mean yaw
/// and nose errors, median time, and the mean ± SD RMSD per generation (Fig. 6.4).
struct HeadSummary {
  struct Stat {
    double mean = 0, sd = 0;  ///< NaN when undefined (SD: fewer than 2 values)
    int n = 0;
  };
  int trials = 0, ok = 0;
  std::map<std::string, int> failures;  ///< by status
  Stat rmsd_visible_mm, rmsd_mesh_mm, alpha_deg, a_mm, b_mm, yaw_error_deg, nose_error_mm;
  double median_ms = 0;
  std::vector<double> curve_mean_mm, curve_sd_mm;
};
/// By head name, and "all" over every head. Trials that threw count in `errors`.
struct HeadStudySummary {
  std::map<std::string, HeadSummary> heads;
  int errors = 0;
};
HeadStudySummary summarize_head_study(const StudyRun& run);
/// results.json: {"summary": {head: {...}}, "trials": [records]}.
std::string to_json(const HeadStudySummary& s, const StudyRun& run);
/// table.md: the thesis's numbers beside each head's.
std::string to_markdown(const HeadStudySummary& s);

}  // namespace hemline::task
