#include "hemline/detect/garment_template.hpp"

#include <algorithm>
#include <cstdlib>
#include <set>

#include "hemline/core/error.hpp"
#include "hemline/io/json.hpp"

namespace hemline::detect {

using nlohmann::json;
using namespace hemline::io::strict;

namespace {

Eigen::Vector2d get_vec2(const json& v, const std::string& where) {
  require(v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number(), where,
          ": expected [x, y], got ", v.dump());
  const Eigen::Vector2d p(v[0].get<double>(), v[1].get<double>());
  require(p.allFinite(), where, ": coordinates must be finite");
  return p;
}

}  // namespace

void GarmentTemplate::validate(const std::string& who) const {
  const std::string w = who + " (template '" + category + "')";
  require(!category.empty(), who, ": template category is empty");
  require(polygon.size() >= 3, w, ": polygon needs >= 3 vertices, got ", polygon.size());
  require(signed_area(polygon) > 0, w, ": polygon must be counterclockwise (its area is ",
          signed_area(polygon), ")");
  turning_function(polygon);  // throws if it intersects itself
  const int n = static_cast<int>(polygon.size());
  require(!openings.empty(), w, ": a template needs at least one opening");
  std::set<std::string> names;
  for (std::size_t k = 0; k < openings.size(); ++k) {
    const TemplateOpening& o = openings[k];
    require(!o.name.empty() && names.insert(o.name).second, w, ": opening ", k, " name '", o.name,
            "' is empty or used twice");
    require(o.from >= 0 && o.from < n && o.to >= 0 && o.to < n && o.from != o.to, w, ": opening '",
            o.name, "' vertices ", o.from, " -> ", o.to, " must be two different vertices of the ",
            n, "-gon");
  }
  require(skeleton_center.allFinite(), w, ": skeleton centre must be finite");
  require(skeleton_ends.size() == openings.size(), w, ": skeleton has ", skeleton_ends.size(),
          " ends for ", openings.size(), " openings");
}

GarmentTemplate parse_template(const std::string& text, const std::string& source) {
  const json j = parse_json(text, source);
  check_keys(j,
             {"format", "version", "category", "note", "units", "polygon", "openings", "skeleton"},
             source);
  require(get_string(j, "format", source) == "hemline-garment-template", source,
          ": 'format' must be \"hemline-garment-template\"");
  require(get_int(j, "version", source) == 1, source, ": only version 1 is known");
  GarmentTemplate t;
  t.category = get_string(j, "category", source);
  if (j.contains("note")) t.note = get_string(j, "note", source);
  if (j.contains("units")) get_string(j, "units", source);
  const json& poly = need(j, "polygon", source);
  require(poly.is_array(), source, ": 'polygon' must be an array of [x, y]");
  for (std::size_t i = 0; i < poly.size(); ++i)
    t.polygon.push_back(get_vec2(poly[i], to_message(source, ": polygon[", i, "]")));
  const json& ops = need(j, "openings", source);
  require(ops.is_array(), source, ": 'openings' must be an array");
  for (std::size_t i = 0; i < ops.size(); ++i) {
    const std::string w = to_message(source, ": openings[", i, "]");
    check_keys(ops[i], {"name", "from", "to"}, w);
    t.openings.push_back(
        {get_string(ops[i], "name", w), get_int(ops[i], "from", w), get_int(ops[i], "to", w)});
  }
  const json& sk = need(j, "skeleton", source);
  check_keys(sk, {"center", "ends"}, source + ": skeleton");
  t.skeleton_center =
      get_vec2(need(sk, "center", source + ": skeleton"), source + ": skeleton centre");
  const json& ends = need(sk, "ends", source + ": skeleton");
  require(ends.is_array(), source, ": skeleton 'ends' must be an array");
  for (std::size_t i = 0; i < ends.size(); ++i)
    t.skeleton_ends.push_back(get_vec2(ends[i], to_message(source, ": skeleton ends[", i, "]")));
  t.validate(source);
  return t;
}

GarmentTemplate read_template(const std::filesystem::path& path) {
  return parse_template(read_text_file(path, "garment template"), path.string());
}

std::vector<GarmentTemplate> read_templates(const std::filesystem::path& dir) {
  require(std::filesystem::is_directory(dir), dir.string(), ": not a template directory");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  require(!files.empty(), dir.string(), ": no *.json garment templates");
  std::vector<GarmentTemplate> out;
  for (const auto& f : files) out.push_back(read_template(f));
  return out;
}

std::filesystem::path template_dir() {
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv("HEMLINE_DATA"); env && *env)
    candidates.emplace_back(std::filesystem::path(env) / "templates");
  candidates.emplace_back(std::filesystem::path(HEMLINE_DATA_DIR) / "templates");
  for (const auto& c : candidates)
    if (std::filesystem::is_directory(c)) return c;
  fail("garment templates not found (looked in $HEMLINE_DATA/templates and ", HEMLINE_DATA_DIR,
       "/templates)");
}

std::vector<GarmentTemplate> thesis_templates() {
  std::vector<GarmentTemplate> out;
  for (const char* name : {"leg_warmer", "pants", "sweater"})
    out.push_back(read_template(template_dir() / (std::string(name) + ".json")));
  return out;
}

std::vector<GarmentTemplate> all_templates() {
  return read_templates(template_dir());
}

std::vector<GarmentTemplate> templates_by_name(const std::string& spec) {
  if (spec == "thesis") return thesis_templates();
  if (spec == "all") return all_templates();
  if (std::filesystem::is_directory(spec)) return read_templates(spec);
  std::vector<GarmentTemplate> out;
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t end = std::min(spec.find(',', start), spec.size());
    const std::string f = spec.substr(start, end - start);
    require(!f.empty(), "templates '", spec, "': empty name");
    out.push_back(read_template(std::filesystem::exists(f) ? std::filesystem::path(f)
                                                           : template_dir() / (f + ".json")));
    start = end + 1;
  }
  return out;
}

}  // namespace hemline::detect
