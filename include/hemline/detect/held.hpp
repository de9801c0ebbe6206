// The opening of a garment held up in front of the depth camera (thesis 4.3.2): surface-normal
// edges → Zhang–Suen thinning → skeleton multigraph → all simple cycles (bounded) → the cycle
// that best meets the length and convexity criteria (Fig. 4.13) → back-projected to 3-D (CSS
// corner polygon, and points 1 cm apart for an ABCM). The robot's grasp and the boundary grasp
// (4.3.1, 4.3.3) are not part of this function.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hemline/core/camera.hpp"
#include "hemline/core/image.hpp"
#include "hemline/topology/cycles.hpp"
#include "hemline/vision/corners.hpp"
#include "hemline/vision/depth_edges.hpp"

namespace hemline::detect {

struct HeldOptions {
  vision::DepthEdgeOptions edges;
  /// More edge settings whose cycles are candidates too (each its own edge map, skeleton graph
  /// and cycle search; the selection runs over all candidates): e.g. finer normals, whose thin
  /// edges keep apart the two sides of a narrow stretch of a rim that thick edges merge. Empty =
  /// `edges` alone (the thesis).
  std::vector<vision::DepthEdgeOptions> extra_edges;
  std::optional<PixelBox> roi;  ///< region of interest (e.g. around the hand); else the image
  /// Edge pixels whose depth is beyond this (m) or missing are dropped, e.g. the background
  /// behind a held garment (the region of interest in depth); 0 = no limit.
  double max_depth_m = 0.0;
  double expected_length_m = 0.0;  ///< opening circumference; 0 = no length criterion
  double length_tolerance = 0.5;   ///< accepted: |length / expected − 1| ≤ this
  int search_radius = 2;           ///< p*: nearest pixel within this of an edge pixel
  /// The selected cycle's 3-D output (corners, ABCM points) takes its pixels' depths from
  /// `cycle_depths(depth, cycle, min(search_radius, r), r)` for r = depth_radius: beyond the
  /// search radius, the nearest depth within search_radius … depth_radius px, chosen along the
  /// cycle (the near lip where the cycle runs a few pixels off it). −1 = search_radius (the
  /// thesis's p*). The candidates' lengths and facings keep the search radius.
  int depth_radius = -1;
  int side_offset = 4;            ///< the left/right pixels of the convexity test
  double min_convex_ratio = 0.5;  ///< the selected cycle must reach this
  /// 0: the cycle with the best convexity ratio is selected (the thesis). > 0: among the cycles
  /// that reach min_convex_ratio, the best ratio − length_weight · |length / expected − 1| (a
  /// piece of the rim closed by a fold is shorter than the rim).
  double length_weight = 0.0;
  int min_cycle_px = 30;  ///< shorter cycles (thinning artefacts) are not candidates
  /// A cycle is selected only if its 3-D points (one per pixel of the cycle, the median-filtered
  /// depth) face the camera at least this much: |cos| of the angle between their plane's normal
  /// and the ray from their centre to the camera (1 facing, 0 edge-on; `loop_shape`). An opening
  /// the camera sees as a closed contour faces it; a cycle whose points' plane is edge-on runs
  /// over surfaces at very different depths (a near rim and a far fold). 0 = no test (the
  /// thesis).
  double min_facing = 0.0;
  /// Edge pixels are grown by this many pixels (a square) before the holes are filled and the
  /// map is thinned: gaps up to twice this wide in an edge contour are bridged, so a rim whose
  /// edge breaks here and there still closes to a cycle. 0 = none.
  int close_gaps_px = 0;
  /// Holes in the edge map (4-connected non-edge areas not touching the image border) smaller
  /// than this many pixels are filled before thinning: each would become a tiny cycle of the
  /// skeleton graph (thick noisy edges are full of them). 0 = none.
  int fill_holes_px = 60;
  int prefilter_min_edge_px = 60;    ///< edges at least this long are pre-tested for convexity …
  double prefilter_min_ratio = 0.2;  ///< … and dropped below this ratio before the cycle search
  topology::CycleLimits limits{20000, 200000};
  double abcm_spacing_m = 0.01;
  vision::CssOptions corners;
  void validate(const std::string& who) const;
};

enum class HeldStatus { Ok, NoCycle, NoMatch };
const char* to_string(HeldStatus s);

struct HeldDetection {
  HeldStatus status = HeldStatus::NoCycle;
  std::string message;
  BinaryImage edges, thinned;
  /// Summed over the edge settings (as the timings below)
  int graph_vertices = 0, graph_edges = 0, prefiltered_edges = 0;
  std::size_t cycles = 0;
  bool search_complete = true;  ///< false: a cycle limit was hit (the result may miss cycles)
  std::vector<Eigen::Vector2i> cycle_px;  ///< the selected cycle, closed
  double convex_ratio = 0;
  /// 3-D length of the cycle, sampled every 4 px (no staircase excess), its depth median-filtered
  /// along the cycle (no zig-zag between the surfaces of a depth jump)
  double length_m = 0;
  /// CSS corners back-projected (world); a cycle without corners (round) gets 12 vertices
  /// evenly spaced along it instead.
  std::vector<Eigen::Vector3d> boundary;
  std::vector<Eigen::Vector3d> abcm_points;  ///< abcm_spacing_m apart (world)
  /// Every cycle that was a candidate (at least min_cycle_px pixels), in the search's order —
  /// why the selected one won: its 3-D length, convexity ratio, whether the length is within the
  /// tolerance, and its points (world; the median-filtered depth, every 4th pixel).
  struct Candidate {
    int edge_setting = 0;  ///< 0: HeldOptions::edges, k: extra_edges[k − 1]
    double length_m = 0, convex_ratio = 0;
    double facing = 0;  ///< `loop_shape`'s facing of its points (computed when length_ok)
    bool length_ok = false;
    std::vector<Eigen::Vector3d> points;
  };
  std::vector<Candidate> candidates;
  /// Index into candidates of the best-ranked one (the cycle above; with NoMatch below the
  /// minimal ratio); −1: no candidate.
  int selected = -1;
  int edge_setting = 0;  ///< the selected cycle's (the pictures edges/thinned are its)
  double edges_ms = 0, thinning_ms = 0, graph_ms = 0, cycles_ms = 0, select_ms = 0, total_ms = 0;
};

/// How open a loop of points is — √(λ₂/λ₁) of its 3-D PCA (1 round, ≈ 0 a slit) — and how
/// squarely it faces `eye`: |cos| of the angle between its normal (least principal axis) and the
/// ray from its centre to `eye` (1 facing, 0 edge-on).
struct LoopShape {
  double openness = 0, facing = 0;
};
/// @throws InvalidArgument for fewer than 3 points or non-finite ones.
LoopShape loop_shape(const std::vector<Eigen::Vector3d>& loop, const Eigen::Vector3d& eye);

/// Share of a pixel chain's points that satisfy the convexity criterion of Fig. 4.13: the nearest
/// pixel p* within `radius` is closer to the camera than the pixels `offset` to the left and right
/// of the chain (no depth there counts as farther). `closed`: the chain wraps around.
double convexity_ratio(const std::vector<Eigen::Vector2i>& chain, const DepthImage& depth,
                       int radius, int offset, bool closed);

/// The depth of each pixel of a closed pixel chain (e.g. a cycle): the nearest depth within r0
/// px (the thesis's p*); with r1 > r0, the nearest within one of the radii r0 … r1, chosen
/// jointly along the chain (a Viterbi search on the cycle) for the least total depth change
/// between consecutive pixels (the closing pair included) plus 1 mm per pixel and radius step
/// beyond r0. A rim is the near lip of a depth jump: where the chain runs a few pixels off it on
/// the far side, a larger radius reaches the lip and keeps the chain on it, while a nearer
/// surface that only a larger radius reaches for a few pixels (a fold in front) would cost two
/// jumps and is not taken. NaN: no depth within r1 (within r0 when r1 = r0).
/// @throws InvalidArgument unless 0 ≤ r0 ≤ r1 < r0 + 255.
std::vector<float> cycle_depths(const DepthImage& depth, const std::vector<Eigen::Vector2i>& chain,
                                int r0, int r1);

/// `exclude` (optional, the depth's size): pixels whose edges are dropped, e.g. the robot's own
/// pixels from the self-filter (thesis 4.1.2) — the hand holding the garment is not its opening.
/// @throws InvalidArgument for a depth image or mask whose size differs from the camera's, or bad
///   options.
HeldDetection detect_held(const DepthImage& depth, const Camera& camera,
                          const HeldOptions& options = {}, const BinaryImage* exclude = nullptr);

/// How far apart two detected loops (e.g. two frames' abcm_points) are: the larger of the two
/// mean distances, each loop's points to the other's closed polyline (a piece of a rim is near
/// the whole rim, not the whole rim near it). @throws InvalidArgument for a loop of < 2 points.
double loop_disagreement_m(const std::vector<Eigen::Vector3d>& a,
                           const std::vector<Eigen::Vector3d>& b);

struct FrameConsensus {
  int index = -1;   ///< the loop with the most others within the tolerance (ties: the latest)
  int support = 0;  ///< loops within the tolerance of it, itself included
};
/// Which of several frames' detections to trust (a frame's cycle can close across a fold that
/// the other frames' do not): the one most others agree with (loop_disagreement_m ≤
/// tolerance_m). @throws InvalidArgument for no loops, a tolerance ≤ 0 or not finite, or a loop
/// of < 2 points.
FrameConsensus frame_consensus(const std::vector<std::vector<Eigen::Vector3d>>& loops,
                               double tolerance_m);

struct LookAnswer {
  int index = -1;             ///< the frame to act on
  std::vector<int> agreeing;  ///< the frames within the tolerance of it, itself included, in order
};
/// A look's answer from its frames' detected loops: frame_consensus's frame if at least
/// `consensus_frames` agree with it (a majority outvotes the latest frame), else the latest
/// frame. @throws InvalidArgument as frame_consensus, or for consensus_frames < 1.
LookAnswer look_answer(const std::vector<std::vector<Eigen::Vector3d>>& loops, double tolerance_m,
                       int consensus_frames);

/// The detection as JSON (status, graph and cycle counts, the selected cycle in pixels, the 3-D
/// boundary and ABCM points, timings).
std::string to_json(const HeldDetection& d);

}  // namespace hemline::detect
