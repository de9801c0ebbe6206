// hemline model experiments: the ABCM constraint experiments of thesis 5.2 (Figures 5.2, 5.3) as
// SVG and PNG pictures (before: grey, after: red; top and side views) next to a JSON of the
// numbers.
#include <fstream>
#include <iostream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <sstream>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/io/output.hpp"
#include "hemline/model/experiments.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kView = 320;  // pixels per view

// Projects loop points into a view: top (x, y) or side (x, z), scaled to fit `half` metres.
cv::Point2d view_point(const model::Vec3& p, bool side, double half, int view_index) {
  const double u = p.x(), v = side ? p.z() : p.y();
  return {view_index * kView + kView / 2.0 + u / half * (kView * 0.45),
          kView / 2.0 - v / half * (kView * 0.45)};
}

void draw(const model::ExperimentResult& r, const fs::path& svg, const fs::path& png) {
  double half = 1e-9;
  model::Vec3 c = model::Vec3::Zero();
  for (const auto& p : r.before) c += p;
  c /= static_cast<double>(r.before.size());
  for (const auto* l : {&r.before, &r.after})
    for (const auto& p : *l) half = std::max(half, (p - c).cwiseAbs().maxCoeff());
  cv::Mat img(kView, 2 * kView, CV_8UC3, cv::Scalar(255, 255, 255));
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 2 * kView << "\" height=\""
    << kView + 24 << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (int view = 0; view < 2; ++view) {
    for (int k = 0; k < 2; ++k) {
      const auto& l = k == 0 ? r.before : r.after;
      std::vector<cv::Point> pts;
      s << "<polygon fill=\"none\" stroke=\"" << (k == 0 ? "#999999" : "#d62728")
        << "\" stroke-width=\"1.5\" points=\"";
      for (const auto& p : l) {
        const cv::Point2d q = view_point(p - c, view == 1, half, view);
        s << q.x << "," << q.y << " ";
        pts.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
      }
      s << "\"/>\n";
      cv::polylines(img, pts, true, k == 0 ? cv::Scalar(153, 153, 153) : cv::Scalar(40, 39, 214), 2,
                    cv::LINE_AA);
    }
  }
  const std::string caption =
      to_message(r.name, ": Wr ", r.writhe_before, " -> ", r.writhe_after, ", min angle ",
                 r.min_angle_before * 180 / std::numbers::pi, " -> ",
                 r.min_angle_after * 180 / std::numbers::pi, " deg");
  s << "<text x=\"6\" y=\"" << kView + 16 << "\" font-family=\"sans-serif\" font-size=\"12\">"
    << caption << " (left: top view, right: side view; grey before, red after)</text>\n</svg>\n";
  cv::putText(img, "top", {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(img, "side", {kView + 6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  io::write_file_atomic(svg, s.str());
  write_png(png, img);
}

json result_json(const model::ExperimentResult& r) {
  const double deg = 180 / std::numbers::pi;
  return json{{"name", r.name},
              {"iterations", r.iterations},
              {"writhe", {r.writhe_before, r.writhe_after}},
              {"planarity_rms_m", {r.planarity_rms_before, r.planarity_rms_after}},
              {"min_angle_deg", {r.min_angle_before * deg, r.min_angle_after * deg}},
              {"mean_angle_deg", {r.mean_angle_before * deg, r.mean_angle_after * deg}},
              {"target_angle_deg", r.target_angle * deg},
              {"arc_length_m", {r.length_before, r.length_after}}};
}

}  // namespace

void add_model(CLI::App& app) {
  auto* model = app.add_subcommand(
      "model", "Active Boundary Component Models and Active Skeleton Models (thesis 5.2)");
  model->require_subcommand(1);
  auto* exp = model->add_subcommand("experiments",
                                    "Reproduce the constraint experiments of Figures 5.2 and 5.3");
  auto out = std::make_shared<std::string>("out/model");
  auto iterations = std::make_shared<int>(200);
  exp->add_option("--out", *out, "Output directory (default out/model)");
  exp->add_option("--iterations", *iterations, "Constraint projection iterations (default 200)");
  auto eo = std::make_shared<model::EntanglementOptions>();
  exp->add_option("--plan-stiffness-c", eo->c_plan_c,
                  "Fig. 5.3(c)'s planarity stiffness c_s (default 1, the thesis's reading: stiffer "
                  "than (d)'s 0.05)");
  exp->add_option("--k-plan", eo->k_plan, "k_plan of the planarity constraints (default 0.85)");
  exp->add_option("--coil-points", eo->coil_points,
                  "Points of the coil of Fig. 5.3(a) (default 50)");
  exp->callback([out, iterations, eo] {
    const fs::path dir = *out;
    fs::create_directories(dir);
    std::vector<model::ExperimentResult> all{model::smoothness_experiment(*iterations)};
    for (auto& r : model::entanglement_experiments(*iterations, *eo)) all.push_back(std::move(r));
    json j = json::array();
    for (const auto& r : all) {
      draw(r, dir / (r.name + ".svg"), dir / (r.name + ".png"));
      j.push_back(result_json(r));
      std::cout << r.name << ": writhe " << r.writhe_before << " -> " << r.writhe_after
                << ", planarity rms " << r.planarity_rms_before << " -> " << r.planarity_rms_after
                << " m, min angle " << r.min_angle_before * 180 / std::numbers::pi << " -> "
                << r.min_angle_after * 180 / std::numbers::pi << " deg\n";
    }
    io::write_file_atomic(dir / "experiments.json", j.dump(2) + "\n");
    std::cout << "wrote " << all.size() << " SVG/PNG pictures and experiments.json to "
              << dir.string() << "\n";
  });
}

}  // namespace hemline::cli
