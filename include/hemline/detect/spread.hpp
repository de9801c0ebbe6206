// Opening detection on a garment spread out on a table (thesis 4.2.2) and the initial Active
// Skeleton Model / ABCM points (5.3.1):
//   1. hybrid segmentation (vision/segmentation.hpp) above the table plane (given or RANSAC),
//   2. the garment's outline projected into a plane frame (view ray ∩ table), resampled, and its
//      CSS corners (vision/corners.hpp) → polygon,
//   3. turning-function matching against every template (turning.hpp) → category, u, φ,
//   4. opening search: approximately linear polygon segments minimising F (eqs. 4.9–4.14),
//   5. 3-D: each opening a rectangle 1 cm high on the table, points every 1 cm for its ABCM, and
//      the template skeleton deformed onto the openings.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hemline/core/frame.hpp"
#include "hemline/detect/garment_template.hpp"
#include "hemline/vision/corners.hpp"
#include "hemline/vision/plane.hpp"
#include "hemline/vision/segmentation.hpp"

namespace hemline::detect {

struct OpeningSearchOptions {
  /// Approximately linear: vertices between the ends lie within these distances of the chord,
  /// as fractions of the perimeter — outside the polygon (to the right of the chord) and inside
  /// (to its left, relaxed for concave openings such as a neckline).
  double outlying_threshold = 0.01;
  double inlying_threshold = 0.04;
  double alpha_arc = 1.0;  ///< α₁ … α₄ of eq. 4.10 (thesis defaults)
  double alpha_dist = 0.5;
  double alpha_orient = 0.5;
  double alpha_length = 0.5;
  void validate(const std::string& who) const;
};

/// One opening found on a polygon: the segment from vertex `from` to `to` (counterclockwise).
struct PolygonOpening {
  std::string name;
  int from = 0, to = 0;
  double cost = 0, f_arc = 0, f_dist = 0, f_orient = 0, f_length = 0;
};

/// The opening search of eqs. 4.9–4.14 on a counterclockwise polygon (any scale), given the
/// template it matched and the match (u, φ). Openings get disjoint segments (greedy by cost).
/// @throws InvalidArgument for a polygon with < 3 vertices or invalid options.
std::vector<PolygonOpening> find_openings(const Polygon2& polygon, const GarmentTemplate& t,
                                          const TurningMatch& match,
                                          const OpeningSearchOptions& options = {});

/// The template laid onto the polygon (perimeter and centroid matched, rotated by −φ), in the
/// polygon's coordinates — what Fig. 4.5 draws in blue.
Polygon2 overlay_template(const Polygon2& polygon, const GarmentTemplate& t,
                          const TurningMatch& match);
/// One template point (e.g. its skeleton centre) under the same overlay.
Eigen::Vector2d overlay_point(const Polygon2& polygon, const GarmentTemplate& t,
                              const TurningMatch& match, const Eigen::Vector2d& p);

/// Turning-function classification of a polygon against templates (eq. 4.8 per template).
struct Classification {
  std::vector<std::pair<std::string, double>> scores;  ///< m(X, Y) per template, in order
  std::size_t best = 0;                                ///< index of the smallest
  TurningMatch match;                                  ///< against the best
};
/// @throws InvalidArgument for no templates or a polygon without a turning function (fewer than
///   3 vertices, zero area, self-intersecting).
Classification classify_polygon(const Polygon2& polygon,
                                const std::vector<GarmentTemplate>& templates);

enum class SpreadStatus {
  Ok,
  NoTable,          ///< no support plane given or found
  NoGarment,        ///< nothing large enough above the table
  SeveralGarments,  ///< more than one large region above the table
  CutByBorder,      ///< the garment touches the image border (outline incomplete)
  NoMatch,          ///< no template within max_match_distance
  BadOutline        ///< too few corners or a self-intersecting polygon
};
const char* to_string(SpreadStatus s);

/// Where the outline's view rays meet the table's parallel: at the table itself (the thesis), or
/// at the measured height of the garment's edge (median height of its points 3–8 px inside the
/// outline; 0 if none has depth) — a garment's edge lies above the table, and seen obliquely its
/// silhouette projected onto the table is pushed away from the camera by height / tan(elevation).
enum class EdgeHeight { Table, Measured };
/// "table", "measured".
const char* to_string(EdgeHeight e);
/// @throws InvalidArgument for other names.
EdgeHeight parse_edge_height(const std::string& name);

struct SpreadDetectorOptions {
  EdgeHeight edge_height = EdgeHeight::Measured;
  std::vector<GarmentTemplate> templates;  ///< empty: thesis_templates()
  std::optional<vision::Plane> table;      ///< normal towards the garment; else RANSAC
  vision::PlaneFitOptions plane_fit;
  vision::HybridSegmentationOptions segmentation;
  double contour_spacing_m = 0.005;  ///< outline resampling before the corner detector
  vision::CssOptions corners;
  /// Corners moved to the intersection of lines fitted to their arms (vision::refine_corners,
  /// leaving out 3σ samples per end; at most 3 cm) — the outline rounds corners off; false keeps
  /// the CSS corner points (the thesis).
  bool refine_corners = true;
  OpeningSearchOptions openings;
  double max_match_distance = 0.8;        ///< larger best m(X, Y): NoMatch
  int min_garment_px = 800;               ///< smaller regions are ignored
  double second_garment_fraction = 0.25;  ///< another region this large: SeveralGarments
  double boundary_height_m = 0.01;        ///< height of the rectangular boundary components
  double abcm_spacing_m = 0.01;           ///< ABCM point spacing (thesis 5.3.1: 1 cm)
  void validate(const std::string& who) const;
};

struct SpreadOpening {
  std::string name;
  Eigen::Vector3d a, b;                      ///< contact line with the table (world)
  std::vector<Eigen::Vector3d> rectangle;    ///< a, b, b + h n, a + h n
  std::vector<Eigen::Vector3d> abcm_points;  ///< along the rectangle, abcm_spacing_m apart
  PolygonOpening segment;                    ///< on `polygon`
};

struct SpreadDetection {
  SpreadStatus status = SpreadStatus::NoTable;
  std::string message;   ///< what went wrong, or empty
  std::string category;  ///< best template (empty unless status is Ok)
  std::vector<std::pair<std::string, double>> scores;  ///< m(X, Y) per template
  TurningMatch match;                                  ///< of the best template
  vision::Plane table;
  double edge_height_m = 0;  ///< height of the plane the outline was intersected with
  Eigen::Vector3d plane_origin = Eigen::Vector3d::Zero();  ///< plane frame: origin, axes
  Eigen::Vector3d plane_x = Eigen::Vector3d::UnitX(), plane_y = Eigen::Vector3d::UnitY();
  vision::HybridSegmentation segmentation;
  std::vector<Eigen::Vector2d> contour_px;  ///< outline in image pixels
  Polygon2 contour;                         ///< outline in the plane frame (m), resampled
  Polygon2 polygon;                         ///< CSS corners, plane frame, counterclockwise
  std::vector<SpreadOpening> openings;      ///< in template order
  Eigen::Vector3d skeleton_center = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> skeleton_ends;  ///< one per opening
  double segmentation_ms = 0, outline_ms = 0, matching_ms = 0, openings_ms = 0, total_ms = 0;
  /// A plane-frame point in the world.
  Eigen::Vector3d to_world(const Eigen::Vector2d& q, double height = 0) const;
};

/// @throws InvalidArgument for a frame without an organized cloud or colour image of its size,
///   invalid templates or options. Failures of the scene (no table, no or several garments, …)
///   are statuses, not exceptions.
SpreadDetection detect_spread(const Frame& frame, const SpreadDetectorOptions& options = {});

/// A named 3-D line segment (an opening's contact line with the table).
struct NamedSegment {
  std::string name;
  Eigen::Vector3d a, b;
};

/// Errors of detected against true segments as in Table 4.2: position (distance of the
/// midpoints), length (|difference|), orientation (angle between the undirected lines).
struct SegmentError {
  std::string detected, truth;
  double position_m = 0, length_m = 0, orientation_deg = 0;
  double length_signed_m = 0;  ///< detected − true length
};

/// Pairs each true segment with a detected one, one to one, minimising the total position error
/// (all assignments are tried; the templates' openings are symmetric, e.g. a leg warmer's two
/// ends, so names are not used to pair). Unpaired segments (different counts) are left out.
/// @throws InvalidArgument for more than 8 segments on either side.
std::vector<SegmentError> segment_errors(const std::vector<NamedSegment>& detected,
                                         const std::vector<NamedSegment>& truth);

/// The detection as JSON (status, category, scores, openings in 3-D, skeleton, polygon,
/// timings).
std::string to_json(const SpreadDetection& d);

}  // namespace hemline::detect
