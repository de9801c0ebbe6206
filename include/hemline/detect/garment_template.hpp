// Garment templates (thesis 4.2.1, Fig. 4.2, and the template skeletons of 5.3.1, Fig. 5.5): a
// prototype outline of a spread garment, which of its segments are openings, and its star
// skeleton. Stored as JSON (data/templates/*.json):
//
//   {"format": "hemline-garment-template", "version": 1, "category": "pants",
//    "note": "...", "units": "...",
//    "polygon": [[x, y], ...],                        metres, counterclockwise seen from above
//    "openings": [{"name": "waist", "from": 5, "to": 6}, ...],
//                                                     the outline from vertex `from` to `to`
//                                                     (counterclockwise, cyclic) is the opening
//    "skeleton": {"center": [x, y], "ends": [[x, y], ...]}}   one end per opening, in order
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "hemline/detect/turning.hpp"

namespace hemline::detect {

struct TemplateOpening {
  std::string name;
  int from = 0, to = 1;
};

struct GarmentTemplate {
  std::string category;
  std::string note;
  Polygon2 polygon;  ///< counterclockwise
  std::vector<TemplateOpening> openings;
  Eigen::Vector2d skeleton_center = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> skeleton_ends;  ///< one per opening
  /// @throws InvalidArgument naming `who` for < 3 vertices, a clockwise or self-intersecting
  ///   polygon, opening indices out of range or equal, duplicate names, or a skeleton whose end
  ///   count differs from the opening count.
  void validate(const std::string& who) const;
};

/// @throws InvalidArgument naming the file for malformed JSON, unknown keys, wrong format or
///   version, or an invalid template.
GarmentTemplate read_template(const std::filesystem::path& path);
/// Parses a template from JSON text; `source` names it in errors.
GarmentTemplate parse_template(const std::string& text, const std::string& source);
/// Every *.json in `dir`, sorted by file name. @throws InvalidArgument if none is found.
std::vector<GarmentTemplate> read_templates(const std::filesystem::path& dir);

/// The directory of the shipped templates: $HEMLINE_DATA/templates, else the source tree's
/// data/templates. @throws InvalidArgument if neither exists.
std::filesystem::path template_dir();
/// The thesis's template set (Fig. 4.2): leg_warmer, pants, sweater.
std::vector<GarmentTemplate> thesis_templates();
/// Every shipped template (the thesis's three plus shorts, skirt, sock, t_shirt).
std::vector<GarmentTemplate> all_templates();
/// A template set by name: "thesis", "all", a directory of *.json, or a comma-separated list of
/// template files or shipped names (e.g. "pants,skirt"). @throws InvalidArgument if one is
/// missing or invalid.
std::vector<GarmentTemplate> templates_by_name(const std::string& spec);

}  // namespace hemline::detect
