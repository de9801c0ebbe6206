#include "hemline/task/spread_study.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/detect/figures.hpp"
#include "json_fields.hpp"
#include "stats.hpp"

namespace hemline::task {

using namespace hemline::sim;
using nlohmann::json;
namespace fs = std::filesystem;

std::vector<SpreadScene> spread_test_set(double deformed_drop_m) {
  require(std::isfinite(deformed_drop_m) && deformed_drop_m >= 0,
          "spread_test_set: drop height must be >= 0");
  struct Size {
    GarmentKind kind;
    GarmentDims dims;
  };
  // Child sizes (the thesis's test set was child garments), three shapes per category.
  const std::vector<std::vector<Size>> sizes{
      {{GarmentKind::LegWarmer, {{"circumference", 0.26}, {"length", 0.30}}},
       {GarmentKind::LegWarmer, {{"circumference", 0.30}, {"length", 0.38}}},
       {GarmentKind::LegWarmer, {{"circumference", 0.36}, {"length", 0.45}}}},
      {{GarmentKind::Pants,
        {{"waist_circumference", 0.56},
         {"length", 0.45},
         {"crotch_depth", 0.16},
         {"hem_circumference", 0.24}}},
       {GarmentKind::Pants,
        {{"waist_circumference", 0.64},
         {"length", 0.55},
         {"crotch_depth", 0.19},
         {"hem_circumference", 0.28}}},
       {GarmentKind::Pants,
        {{"waist_circumference", 0.72},
         {"length", 0.62},
         {"crotch_depth", 0.24},
         {"hem_circumference", 0.30}}}},
      {{GarmentKind::Sweater,
        {{"chest_circumference", 0.64},
         {"length", 0.34},
         {"sleeve_length", 0.22},
         {"sleeve_circumference", 0.22},
         {"neck_width", 0.12},
         {"neck_depth", 0.03}}},
       {GarmentKind::Sweater,
        {{"chest_circumference", 0.72},
         {"length", 0.40},
         {"sleeve_length", 0.26},
         {"sleeve_circumference", 0.24},
         {"neck_width", 0.14},
         {"neck_depth", 0.04}}},
       {GarmentKind::Sweater,
        {{"chest_circumference", 0.76},
         {"length", 0.45},
         {"sleeve_length", 0.28},
         {"sleeve_circumference", 0.26},
         {"neck_width", 0.16},
         {"neck_depth", 0.05}}}}};
  const std::array<std::array<double, 3>, 4> poses{
      {{0.0, 0.0, 0.0}, {0.04, -0.03, 12.0}, {-0.03, 0.04, -18.0}, {0.02, 0.05, 180.0}}};
  const std::array<Texture, 3> garment_textures{
      Texture::stripes({200, 40, 50}, {235, 225, 210}, 0.04, Eigen::Vector3d::UnitY()),
      Texture::solid({40, 90, 190}), Texture::solid({230, 200, 60})};
  std::vector<SpreadScene> out;
  for (const char* table : {"black", "multicoloured"})
    for (std::size_t c = 0; c < sizes.size(); ++c)
      for (std::size_t s = 0; s < sizes[c].size(); ++s)
        for (std::size_t p = 0; p < poses.size(); ++p) {
          SpreadScene sc;
          sc.category = to_string(sizes[c][s].kind);
          sc.table = table;
          sc.size = static_cast<int>(s);
          sc.pose = static_cast<int>(p);
          sc.drop_height = deformed_drop_m;
          sc.id = to_message(sc.category, "-size", s, "-pose", p, "-", table);
          SceneDescription& d = sc.scene;
          d.source = "spread test set: " + sc.id;
          d.robot = false;
          d.table_half_size = {0.7, 0.7};
          d.table_texture =
              std::string(table) == "black" ? Texture::solid({22, 22, 24}) : Texture::patches(0.06);
          d.kinect_target = Eigen::Vector3d::Zero();
          d.kinect_distance = 1.15;
          d.kinect_elevation_deg = 70;
          d.kinect_azimuth_deg = 180;
          GarmentPlacement g;
          g.name = "garment";
          g.kind = sizes[c][s].kind;
          g.options.dims = sizes[c][s].dims;
          g.options.spacing = 0.01;
          g.material = woven_material();
          g.position = {poses[p][0], poses[p][1]};
          g.yaw_deg = poses[p][2] + (g.kind == GarmentKind::Sweater ? 90.0 : 0.0);
          g.drop_height = deformed_drop_m;
          g.texture = garment_textures[(c + s + p) % garment_textures.size()];
          d.garments = {g};
          out.push_back(std::move(sc));
        }
  return out;
}

std::vector<TruthOpening> spread_truth(const Workcell& w, std::size_t index) {
  require(index < w.garments().size(), "spread_truth: garment ", index, " of ",
          w.garments().size());
  const GarmentState& g = w.garments()[index];
  const auto& x = g.cloth->positions();
  std::vector<TruthOpening> out;
  for (const Opening& o : g.garment.openings) {
    require(o.loop.size() >= 2, "spread_truth: opening '", o.name, "' has < 2 particles");
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int v : o.loop) mean += x[v].head<2>();
    mean /= static_cast<double>(o.loop.size());
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (int v : o.loop) {
      const Eigen::Vector2d d = x[v].head<2>() - mean;
      C += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    const Eigen::Vector2d axis = es.eigenvectors().col(1);
    // The extreme particles along it: the opening's ends (for a curved opening such as a
    // neckline, the chord between its corners, as an annotator would mark it).
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    Eigen::Vector2d a = mean, b = mean;
    for (int v : o.loop) {
      const double t = axis.dot(x[v].head<2>() - mean);
      if (t < lo) lo = t, a = x[v].head<2>();
      if (t > hi) hi = t, b = x[v].head<2>();
    }
    out.push_back({o.name, {a.x(), a.y(), 0.0}, {b.x(), b.y(), 0.0}});
  }
  return out;
}

StudyRun run_spread_study(const SpreadStudyOptions& o) {
  require(std::isfinite(o.settle_s) && o.settle_s >= 0, "run_spread_study: settle ", o.settle_s,
          " s must be >= 0");
  require(o.figures >= 0, "run_spread_study: figures = ", o.figures, " must be >= 0");
  o.detector.validate("run_spread_study");
  const std::vector<SpreadScene> scenes = spread_test_set(o.drop_m);
  detect::SpreadDetectorOptions detector = o.detector;
  if (detector.templates.empty()) detector.templates = detect::thesis_templates();
  // Figures: the first `figures` scenes of each category and table (in the set's order).
  std::vector<int> rank(scenes.size());
  std::map<std::string, int> seen;
  for (std::size_t k = 0; k < scenes.size(); ++k)
    rank[k] = seen[scenes[k].category + scenes[k].table]++;
  Study study;
  study.name = "spread";
  study.settings =
      json{{"drop_m", o.drop_m}, {"settle_s", o.settle_s}, {"detector", fields::to_value(detector)}}
          .dump();
  for (std::size_t k = 0; k < scenes.size(); ++k) study.seeds.push_back(k + 1);
  const fs::path figures = o.run.dir.empty() ? fs::path() : o.run.dir / "figures";
  study.run = [&](int k, std::uint64_t seed) {
    const SpreadScene& sc = scenes[static_cast<std::size_t>(k)];
    Workcell w(sc.scene, seed);
    if (o.drop_m > 0) w.step(o.settle_s);
    KinectCapture c;
    w.capture(999 + seed, c);
    const detect::SpreadDetection d = detect::detect_spread(c.frame, detector);
    std::vector<detect::NamedSegment> truth, found;
    for (const auto& t : spread_truth(w)) truth.push_back({t.name, t.a, t.b});
    for (const auto& op : d.openings) found.push_back({op.name, op.a, op.b});
    json r;
    r["id"] = sc.id;
    r["category"] = sc.category;
    r["table"] = sc.table;
    r["status"] = detect::to_string(d.status);
    r["message"] = d.message;
    r["detected"] = d.category;
    const bool correct = d.status == detect::SpreadStatus::Ok && d.category == sc.category;
    r["correct"] = correct;
    json scores = json::object();
    for (const auto& [name, m] : d.scores) scores[name] = m;
    r["scores"] = scores;
    r["time_ms"] = d.total_ms;
    json errs = json::array();
    if (correct)
      for (const auto& e : detect::segment_errors(found, truth))
        errs.push_back({{"detected", e.detected},
                        {"truth", e.truth},
                        {"position_mm", 1000 * e.position_m},
                        {"length_mm", 1000 * e.length_m},
                        {"length_signed_mm", 1000 * e.length_signed_m},
                        {"orientation_deg", e.orientation_deg}});
    r["errors"] = errs;
    if (!figures.empty() && o.figures > 0 &&
        (rank[static_cast<std::size_t>(k)] < o.figures || !correct)) {
      fs::create_directories(figures);
      detect::write_spread_figures(figures / sc.id, c.frame, d, detector.templates);
    }
    return r.dump();
  };
  return run_study(study, o.run);
}

SpreadSummary summarize_spread(const StudyRun& run) {
  SpreadSummary s;
  std::map<std::string, std::map<std::string, std::vector<double>>> st;
  std::map<std::string, std::vector<double>> times;
  for (const char* t : {"black", "multicoloured"}) s.tables[t];
  for (const TrialRecord& tr : run.trials) {
    if (!tr.ok()) {
      ++s.errors;
      continue;
    }
    const json r = json::parse(tr.result);
    const std::string t = r.at("table").get<std::string>();
    SpreadTableSummary& ts = s.tables[t];
    ++ts.scenes;
    ts.correct += r.at("correct").get<bool>();
    times[t].push_back(r.at("time_ms").get<double>());
    for (const auto& e : r.at("errors"))
      for (const char* q : {"position_mm", "length_mm", "orientation_deg"})
        st[t][q].push_back(e.at(q).get<double>());
  }
  for (auto& [t, ts] : s.tables) {
    auto stat = [&](const char* q) {
      const std::vector<double>& v = st[t][q];
      return SpreadTableSummary::Stat{mean_of(v), sd_of(v), static_cast<int>(v.size())};
    };
    ts.position_mm = stat("position_mm");
    ts.length_mm = stat("length_mm");
    ts.orientation_deg = stat("orientation_deg");
    std::vector<double> tv = times[t];
    std::sort(tv.begin(), tv.end());
    ts.median_time_ms = tv.empty() ? NAN : tv[tv.size() / 2];
  }
  return s;
}

std::string to_json(const SpreadSummary& s, const StudyRun& run) {
  json summary = json::object();
  for (const auto& [t, ts] : s.tables) {
    auto stat = [](const SpreadTableSummary::Stat& x) {
      return json{{"mean", x.mean}, {"sd", x.sd}, {"n", x.n}};
    };
    summary[t] = {{"position_mm", stat(ts.position_mm)},
                  {"length_mm", stat(ts.length_mm)},
                  {"orientation_deg", stat(ts.orientation_deg)},
                  {"correct", ts.correct},
                  {"scenes", ts.scenes},
                  {"median_time_ms", ts.median_time_ms}};
  }
  json scenes = json::array();
  for (const TrialRecord& r : run.trials)
    if (r.ok()) scenes.push_back(json::parse(r.result));
  return json{{"summary", summary}, {"scenes", scenes}, {"errors", s.errors}}.dump(1) + "\n";
}

std::string to_markdown(const SpreadSummary& s) {
  std::ostringstream md;
  md << "| error w.r.t. ground truth | black mean | black SD | multicoloured mean | "
        "multicoloured SD |\n|---|---|---|---|---|\n";
  const SpreadTableSummary& b = s.tables.at("black");
  const SpreadTableSummary& m = s.tables.at("multicoloured");
  auto row = [&](const char* q, const SpreadTableSummary::Stat& x,
                 const SpreadTableSummary::Stat& y) {
    md << "| " << q << " | " << std::fixed << std::setprecision(1) << x.mean << " | " << x.sd
       << " | " << y.mean << " | " << y.sd << " |\n";
  };
  row("position_mm", b.position_mm, m.position_mm);
  row("length_mm", b.length_mm, m.length_mm);
  row("orientation_deg", b.orientation_deg, m.orientation_deg);
  md << "| classified correctly | " << b.correct << "/" << b.scenes << " | | " << m.correct << "/"
     << m.scenes << " | |\n";
  return md.str();
}

}  // namespace hemline::task
