// The head's pose and size from one depth view (thesis 6.2.1, Figs. 6.1–6.4): the head's points,
// its symmetry plane and nose tip (after Spreeuwers 2011, thesis ref. [169]), the face's tilt α
// from a cylinder, the proportion heuristics of Fig. 6.2 with eq. 6.4, and Active-CMA-ES over
// (a, γ', C_v, C_w) minimising the mean squared distance of the upper head's points from the
// ellipsoid (exact distances, head/ellipsoid.hpp).
//
// World frame z up (the head stands upright, β = 0 as in the thesis). The steps:
//  1. Region (head_region): the largest connected region of a cloud's points inside a box; two
//     pixels are linked when they are 8-neighbours in the organized cloud and closer than
//     `link_m` in space.
//  2. Symmetry (Fig. 6.1a): for each yaw γ in the camera's horizontal direction ± yaw_range_deg
//     (steps of yaw_step_deg, thesis 1°), the points are projected onto the vertical plane
//     facing d(γ) = (cos γ, sin γ, 0) through their centroid m: a range image with cells of
//     pixel_m, column s = (p − m)·u, u = d × z, row from z, value r = (p − m)·d (the largest
//     per cell: the surface nearest the viewer in that direction). For each mirror column a
//     (|s| ≤ max_shift_m) the symmetry measure is the mean |I(row, a − j) − I(row, a + j)| over
//     the rows and 1 ≤ j ≤ band_m/pixel_m where both cells hold a point; a pair count below
//     min_overlap × the band's cells holding a point (halved) makes the measure undefined. Cells
//     are centred on s = 0 and the axes move in half cells, so that pairs mirror exactly; a
//     cell holds the mean r of its points within 1 cm of its largest (the near surface).
//  3. Nose (Fig. 6.1b, c): at the `candidates` lowest local minima of the measure over (γ, a),
//     normalised cross-correlation of a nose template along the mirror column: the template is
//     exp(−x²/2σₓ²) · exp(−y²/2σ_y²) with σ_y = nose_up_m above its centre, nose_down_m below
//     (the bridge rises gently towards the forehead, the tip falls steeply to the lip), over a
//     window of ±nose_window_m. Both the template and the range image are matched on their
//     detail layer (the image minus its normalised Gaussian blur of σ = detail_sigma_m), so that
//     the smooth dome of a forehead or a ball does not look like a nose; NCC over the cells
//     holding a point (at least 80 % of the window).
//     The best (γ, a, row) is the symmetry plane and nose tip; P_nose is the cell's nearest point.
//     Beyond the thesis, the plane's yaw is then refined in refine_step_deg steps.
//  4. Tilt α: a cylinder of radius cylinder_radius_m whose axis lies in the symmetry plane,
//     along w(α) = z cos α − d sin α, behind the nose by a shift ρ along v(α) = d cos α + z sin α
//     (α > 0 turns the face up); α over ±alpha_range_deg in alpha_step_deg steps (then refined),
//     ρ by golden section, minimising the mean squared distance of the points within the face
//     window (|lateral| ≤ 5 cm, 3 cm below to 7 cm above the nose tip) except the nose itself
//     (within 2.5 cm of P_nose). u = d × z, v = v(α), w = w(α).
//  5. Proportions (Fig. 6.2): d_vert = the `percentile` of the heights (p − P_nose)·w of the
//     points above the nose tip, b = c = ¾ d_vert; a = the `percentile` of |(p − P_nose)·u| of
//     the points above the nose tip (the thesis takes all head points: the shoulders or a stand
//     would make a as wide as they are); C = P_nose − b v + ⅓ c w (eq. 6.4).
//  6. Optimisation: Active-CMA-ES (policy::Cmaes, λ = 8 for n = 4 as in Fig. 6.4) over
//     (a, γ', C_v, C_w): γ' turns the frame and the centre about the axis through P_nose along
//     w, C_v and C_w move the centre along the turned v and w; b = c stay. The objective is the
//     mean loss of the exact distances of the upper head points — those above the initial
//     uv-plane (through the initial C) — evenly thinned to at most max_points.
//  7. Beyond the thesis (off by default): `full` then optimises all nine parameters (centre,
//     rotation vector, a, b, c) from there — meaningful when the points cover the back of the
//     head (several views); `loss` = Huber (δ = huber_m) against hair and outliers.
// Sizes outside [min_a_m, max_a_m] / [min_b_m, max_b_m] are not taken: the result says so.
#pragma once

#include <Eigen/Geometry>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "hemline/core/cloud.hpp"
#include "hemline/head/ellipsoid.hpp"
#include "hemline/policy/cmaes.hpp"

namespace hemline::head {

/// Why a fit did or did not give an ellipsoid.
enum class HeadFitStatus {
  Ok,
  TooFewPoints,     ///< fewer points (or upper-head points) than the fit needs
  SeveralBlobs,     ///< the region holds another connected region nearly as large as the head
  ViewFromBelow,    ///< the camera is below the points' centroid: the top of the head is not seen
  NoSymmetry,       ///< no rotation and shift has a defined symmetry measure
  NoFace,           ///< no nose along any mirror axis (best NCC below min_ncc)
  ImplausibleSize,  ///< a or b outside the plausible head sizes
};
std::string_view to_string(HeadFitStatus s);

/// The head's points (step 1).
struct HeadRegion {
  std::vector<Vec3> points;  ///< of the largest connected region (world frame)
  std::vector<int> pixels;   ///< their indices in the cloud
  int in_box = 0;            ///< valid points inside the box
  int regions = 0;           ///< connected regions inside the box
  int second = 0;            ///< points of the second largest region (0: none)
};
/// @throws InvalidArgument if the cloud is not organized, the box is empty or not finite, or
///   link_m ≤ 0.
HeadRegion head_region(const OrganizedCloud& cloud, const Eigen::AlignedBox3d& box,
                       double link_m = 0.01);

enum class HeadLoss { Squared, Huber };
std::string_view to_string(HeadLoss l);
/// "squared" | "huber". @throws InvalidArgument naming the allowed ones.
HeadLoss parse_head_loss(std::string_view name);

struct HeadFitOptions {
  int min_points = 300;              ///< head points needed (and 100 upper-head points)
  double region_link_m = 0.03;       ///< head_region's link distance (fit_head on a cloud)
  double max_second_fraction = 0.3;  ///< head_region: a second region above this share → blobs
  // 2. symmetry
  double yaw_range_deg = 45, yaw_step_deg = 1;
  double pixel_m = 0.004, band_m = 0.05, max_shift_m = 0.03, min_overlap = 0.5;
  int candidates = 8;
  int max_image_points = 4000;  ///< the range images' points, evenly thinned to at most this
  /// > 0: the chosen plane's yaw refined in these steps within ± yaw_step_deg (and its shift in
  /// half cells within ± 1 cell), minimising the symmetry measure
  double refine_step_deg = 0.25;
  // 3. nose
  double nose_sigma_x_m = 0.009, nose_up_m = 0.02, nose_down_m = 0.008, nose_window_m = 0.03;
  double detail_sigma_m = 0.015;  ///< the detail layer: range minus its Gaussian blur of this σ
  double min_ncc = 0.55;
  // 4. tilt
  double cylinder_radius_m = 0.08, alpha_range_deg = 40, alpha_step_deg = 1;
  // 5. proportions
  double percentile = 0.98;
  // 6. optimisation
  int generations = 30;  ///< thesis Fig. 6.4: converged after 30
  int population = 8;    ///< λ (thesis: 8)
  double sigma0 = 0.5;   ///< in units of (1 cm, 0.05 rad, 1 cm, 1 cm)
  std::uint64_t seed = 1;
  int max_points = 300;  ///< points of the objective (and of the tilt cylinder), evenly thinned
  HeadLoss loss = HeadLoss::Squared;
  double huber_m = 0.005;
  /// Beyond the thesis: optimise b = c too (a fifth parameter in [0.7, 1.3] of eq. 6.4's), from
  /// the curvature of the visible top of the head, instead of keeping the proportion heuristic's
  bool fit_bc = false;
  bool full = false;
  int full_generations = 60;
  // plausible sizes
  double min_a_m = 0.04, max_a_m = 0.14, min_b_m = 0.05, max_b_m = 0.2;
  /// @throws InvalidArgument naming the first option out of range.
  void validate() const;
};

/// The options by name, for settings records and overrides (as detect/fields.hpp).
template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, HeadFitOptions>
void visit_fields(O& o, V&& v) {
  v("min_points", o.min_points);
  v("region_link_m", o.region_link_m);
  v("region_link_m", o.region_link_m);
  v("max_second_fraction", o.max_second_fraction);
  v("yaw_range_deg", o.yaw_range_deg);
  v("yaw_step_deg", o.yaw_step_deg);
  v("pixel_m", o.pixel_m);
  v("band_m", o.band_m);
  v("max_shift_m", o.max_shift_m);
  v("min_overlap", o.min_overlap);
  v("candidates", o.candidates);
  v("max_image_points", o.max_image_points);
  v("refine_step_deg", o.refine_step_deg);
  v("nose_sigma_x_m", o.nose_sigma_x_m);
  v("nose_up_m", o.nose_up_m);
  v("nose_down_m", o.nose_down_m);
  v("nose_window_m", o.nose_window_m);
  v("detail_sigma_m", o.detail_sigma_m);
  v("min_ncc", o.min_ncc);
  v("cylinder_radius_m", o.cylinder_radius_m);
  v("alpha_range_deg", o.alpha_range_deg);
  v("alpha_step_deg", o.alpha_step_deg);
  v("percentile", o.percentile);
  v("generations", o.generations);
  v("population", o.population);
  v("sigma0", o.sigma0);
  v("seed", o.seed);
  v("max_points", o.max_points);
  v("loss", o.loss);
  v("huber_m", o.huber_m);
  v("fit_bc", o.fit_bc);
  v("full", o.full);
  v("full_generations", o.full_generations);
  v("min_a_m", o.min_a_m);
  v("max_a_m", o.max_a_m);
  v("min_b_m", o.min_b_m);
  v("max_b_m", o.max_b_m);
}

struct HeadFit {
  HeadFitStatus status = HeadFitStatus::TooFewPoints;
  std::string reason;   ///< what went wrong, with the numbers (empty when Ok)
  Ellipsoid ellipsoid;  ///< the fit (valid when Ok)
  Ellipsoid initial;    ///< from the heuristics (steps 2–5), when they were reached
  Vec3 nose = Vec3::Constant(std::nan(""));  ///< P_nose
  double yaw = 0;         ///< γ of the symmetry plane (rad, world z; the face looks along d(γ))
  double alpha = 0;       ///< α (rad)
  double symmetry_m = 0;  ///< the chosen plane's symmetry measure
  double ncc = 0;         ///< its nose match
  int points = 0, upper_points = 0;
  double rmsd_m = 0;  ///< of every upper-head point at the end
  /// √ of the best objective so far after each generation (on the thinned points; the first
  /// value is the initial ellipsoid's).
  std::vector<double> rmsd_per_generation;
  double inlier_fraction = 0;  ///< of the upper-head points within 5 mm of the surface
  double confidence = 0;       ///< inlier_fraction × max(0, ncc), in [0, 1]
  policy::StopReason stop = policy::StopReason::None;
  double symmetry_ms = 0, nose_ms = 0, alpha_ms = 0, cmaes_ms = 0;
  bool ok() const { return status == HeadFitStatus::Ok; }
};

/// Steps 2–7 on the head's points (world frame) seen from `viewpoint` (the camera's position).
/// `other_views`: the head's points seen by other cameras (beyond the thesis): the landmarks
/// (steps 2–5) come from the main view, which sees the face, and the optimisation (steps 6–7) and
/// the RMSD take the upper-head points of all views. Bad views come back as a status with a
/// reason. @throws InvalidArgument for invalid options or non-finite points / viewpoint.
HeadFit fit_head(std::span<const Vec3> points, const Vec3& viewpoint,
                 const HeadFitOptions& options = {}, std::span<const Vec3> other_views = {});

/// The whole thesis method on a cloud: head_region(cloud, box) then fit_head (a region with a
/// second region larger than max_second_fraction of the head's is SeveralBlobs; the test is made
/// on this, the main, view). `other_views`: as fit_head's.
HeadFit fit_head(const OrganizedCloud& cloud, const Eigen::AlignedBox3d& box, const Vec3& viewpoint,
                 const HeadFitOptions& options = {}, std::span<const Vec3> other_views = {});
/// The same on a region already found (head_region with options.region_link_m).
HeadFit fit_head(const HeadRegion& region, const Vec3& viewpoint,
                 const HeadFitOptions& options = {}, std::span<const Vec3> other_views = {});

/// Step 2 alone: the `candidates` lowest local minima of the symmetry measure, lowest first.
struct SymmetryCandidate {
  double yaw = 0;        ///< γ (rad): the plane's normal is u = d(γ) × z
  double offset_m = 0;   ///< the plane's signed distance from the points' centroid along u
  double measure_m = 0;  ///< the symmetry measure (mean |range difference|, m)
};
/// Empty when no (γ, a) has a defined measure (or there are no points).
/// @throws InvalidArgument for invalid options or a non-finite viewpoint.
std::vector<SymmetryCandidate> symmetry_candidates(std::span<const Vec3> points,
                                                   const Vec3& viewpoint,
                                                   const HeadFitOptions& options = {});

/// Step 6 alone: Active-CMA-ES over (a, γ', C_v, C_w) from `initial` (b = c kept), γ' about the
/// axis through `pivot` (P_nose) along initial.w(); bounds a ∈ [½, 1½]·a₀, |γ'| ≤ 0.35 rad,
/// |C_v|, |C_w| ≤ 5 cm; `upper` thinned to options.max_points; options.generations generations.
struct Refinement {
  Ellipsoid ellipsoid;
  std::vector<double> rmsd_per_generation;  ///< as HeadFit's
  policy::StopReason stop = policy::StopReason::None;
};
/// @throws InvalidArgument for invalid options, an invalid ellipsoid, no points or non-finite
///   input.
Refinement refine_thesis(std::span<const Vec3> upper, const Ellipsoid& initial, const Vec3& pivot,
                         const HeadFitOptions& options = {});
/// Step 7 alone: all nine parameters (centre ± 5 cm, a rotation vector of up to 0.5 rad, each
/// half length in [½, 1½] of the initial) for options.full_generations generations (λ default).
Refinement refine_full(std::span<const Vec3> points, const Ellipsoid& initial,
                       const HeadFitOptions& options = {});

/// The upper-head points of `points` for an ellipsoid: above its uv-plane.
std::vector<Vec3> upper_points(std::span<const Vec3> points, const Ellipsoid& e);
/// Root mean squared exact distance of `points` from `e` (0 points: NaN).
double rmsd(std::span<const Vec3> points, const Ellipsoid& e);

}  // namespace hemline::head
