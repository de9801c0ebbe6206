// hemline head fit: the head's ellipsoid from one recorded frame (thesis 6.2.1), as JSON and a
// picture like Fig. 6.3; hemline head study: the fit on real head scans in the workcell, at
// random placements (Figs. 6.3–6.4 and the repeatability figures of 6.2.1).
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <sstream>

#include "chart.hpp"
#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/head/fit.hpp"
#include "hemline/io/output.hpp"
#include "hemline/io/sequence.hpp"
#include "hemline/task/head_study.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = std::numbers::pi;

json fit_json(const head::HeadFit& f) {
  auto vec = [](const Eigen::Vector3d& v) {
    return v.allFinite() ? json{v.x(), v.y(), v.z()} : json(nullptr);
  };
  auto ell = [&](const head::Ellipsoid& e) {
    return json{{"center_m", vec(e.center)},
                {"u", vec(e.u())},
                {"v", vec(e.v())},
                {"w", vec(e.w())},
                {"a_m", e.a},
                {"b_m", e.b},
                {"c_m", e.c}};
  };
  json j{{"status", std::string(head::to_string(f.status))},
         {"reason", f.reason},
         {"points", f.points},
         {"upper_points", f.upper_points},
         {"nose_m", vec(f.nose)},
         {"yaw_deg", f.yaw * 180 / kPi},
         {"alpha_deg", f.alpha * 180 / kPi},  // the cylinder's (the landmarks')
         {"symmetry_mm", 1000 * f.symmetry_m},
         {"ncc", f.ncc},
         {"ms",
          {{"symmetry", f.symmetry_ms},
           {"nose", f.nose_ms},
           {"alpha", f.alpha_ms},
           {"cmaes", f.cmaes_ms}}}};
  if (f.initial.a > 0 && f.nose.allFinite()) j["initial"] = ell(f.initial);
  if (f.ok()) {
    j["ellipsoid"] = ell(f.ellipsoid);
    j["rmsd_mm"] = 1000 * f.rmsd_m;
    j["inlier_fraction"] = f.inlier_fraction;
    j["confidence"] = f.confidence;
    j["stop"] = std::string(policy::to_string(f.stop));
    json c = json::array();
    for (double v : f.rmsd_per_generation) c.push_back(1000 * v);
    j["rmsd_per_generation_mm"] = c;
  }
  return j;
}

// Fig. 6.3's views (front, side, diagonal back; and from the top) of the points and the ellipsoid
// with its axes, as SVG and PNG (`stem`.svg, `stem`.png).
void write_fit_figure(const fs::path& stem, const std::vector<Eigen::Vector3d>& pts,
                      const head::HeadFit& f, const Eigen::Vector3d* truth_nose) {
  const bool has = f.ok();
  const head::Ellipsoid& e = f.ellipsoid;
  // View frames: right, up and towards the viewer, about the points' centroid.
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& p : pts) m += p;
  if (!pts.empty()) m /= static_cast<double>(pts.size());
  const Eigen::Vector3d d = has ? Eigen::Vector3d(e.v().x(), e.v().y(), 0).normalized()
                                : Eigen::Vector3d(std::cos(f.yaw), std::sin(f.yaw), 0);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), lat = z.cross(d);
  struct View {
    const char* name;
    Eigen::Vector3d right, up, toward;
  };
  const Eigen::Vector3d back = (-d + 0.6 * z).normalized();  // from behind and above
  const View views[] = {{"front", -lat, z, d},
                        {"side", d, z, -lat},
                        {"diagonal back", lat, lat.cross(back), back},
                        {"top", -lat, d, z}};
  const double half = 0.16, size = 300;  // each panel ±16 cm
  const int W = 4 * static_cast<int>(size) + 50, H = static_cast<int>(size) + 90;
  std::ostringstream svg;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  auto P = [](const Eigen::Vector2d& q) {
    return cv::Point(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
  };
  auto line = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::string& colour,
                  double width) {
    svg << "<line x1=\"" << a.x() << "\" y1=\"" << a.y() << "\" x2=\"" << b.x() << "\" y2=\""
        << b.y() << "\" stroke=\"" << colour << "\" stroke-width=\"" << width << "\"/>\n";
    cv::line(img, P(a), P(b), bgr(colour), static_cast<int>(std::lround(width)), cv::LINE_AA);
  };
  auto dot = [&](const Eigen::Vector2d& q, double r, const std::string& colour, bool filled) {
    svg << "<circle cx=\"" << q.x() << "\" cy=\"" << q.y() << "\" r=\"" << r << "\" "
        << (filled ? "fill=\"" + colour + "\""
                   : "fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"2\"")
        << "/>\n";
    cv::circle(img, P(q), std::max(1, static_cast<int>(std::lround(r))), bgr(colour),
               filled ? -1 : 2, cv::LINE_AA);
  };
  auto text = [&](double x, double y, const std::string& t, const std::string& colour) {
    svg << "<text x=\"" << x << "\" y=\"" << y
        << "\" font-family=\"sans-serif\" font-size=\"12\" fill=\"" << colour << "\">" << t
        << "</text>\n";
    cv::putText(img, t, cv::Point(static_cast<int>(x), static_cast<int>(y)),
                cv::FONT_HERSHEY_SIMPLEX, 0.42, bgr(colour), 1, cv::LINE_AA);
  };
  const std::size_t step = std::max<std::size_t>(1, pts.size() / 4000);
  for (int k = 0; k < 4; ++k) {
    const View& v = views[k];
    const double ox = 10 + k * (size + 10), oy = 30;
    auto map = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d q = p - m;
      return Eigen::Vector2d(ox + (q.dot(v.right) + half) / (2 * half) * size,
                             oy + (half - q.dot(v.up)) / (2 * half) * size);
    };
    const Eigen::Vector2d c0(ox, oy), c1(ox + size, oy), c2(ox + size, oy + size),
        c3(ox, oy + size);
    line(c0, c1, "#888888", 1);
    line(c1, c2, "#888888", 1);
    line(c2, c3, "#888888", 1);
    line(c3, c0, "#888888", 1);
    text(ox + 4, oy - 8, std::string(v.name) + " view", "#000000");
    for (std::size_t i = 0; i < pts.size(); i += step) {
      const bool upper = has && (pts[i] - e.center).dot(e.w()) > 0;
      dot(map(pts[i]), 0.9, upper ? "#555555" : "#bbbbbb", true);
    }
    if (has) {
      // The silhouette: x = C + R S q, |q| = 1, q ⟂ S Rᵀ t (the normal ⟂ the view direction t).
      const Eigen::Vector3d S(e.a, e.b, e.c);
      const Eigen::Vector3d kdir = (e.axes.transpose() * v.toward).cwiseProduct(S).normalized();
      const Eigen::Vector3d e1 = kdir.unitOrthogonal(), e2 = kdir.cross(e1);
      Eigen::Vector2d prev;
      for (int s = 0; s <= 120; ++s) {
        const double t = 2 * kPi * s / 120;
        const Eigen::Vector3d q = std::cos(t) * e1 + std::sin(t) * e2;
        const Eigen::Vector2d p = map(e.center + e.axes * q.cwiseProduct(S));
        if (s > 0) line(prev, p, "#000000", 1.5);
        prev = p;
      }
      const char* colours[] = {"#ee0000", "#00aa00", "#0000ee"};
      const double len[] = {e.a, e.b, e.c};
      for (int a = 0; a < 3; ++a)
        line(map(e.center), map(e.center + len[a] * e.axes.col(a)), colours[a], 2.5);
    }
    if (f.nose.allFinite()) dot(map(f.nose), 4, "#dd00dd", false);
    if (truth_nose != nullptr) {
      const Eigen::Vector2d q = map(*truth_nose);
      line(q + Eigen::Vector2d(-4, -4), q + Eigen::Vector2d(4, 4), "#00aa00", 2);
      line(q + Eigen::Vector2d(-4, 4), q + Eigen::Vector2d(4, -4), "#00aa00", 2);
    }
  }
  const double ly = size + 55;
  text(10, ly,
       "dark: upper-head points (fitted), light: other head points; black: ellipsoid outline;",
       "#000000");
  text(10, ly + 16,
       std::string("axes u (a) red, v (b) green, w (c) blue; magenta o: nose tip found") +
           (truth_nose ? "; green x: nose tip of the mesh" : ""),
       "#000000");
  char status[256];
  if (has)
    std::snprintf(status, sizeof status,
                  "a = %.1f mm, b = c = %.1f mm, alpha = %.1f deg, RMSD %.2f mm", 1000 * e.a,
                  1000 * e.b, f.alpha * 180 / kPi, 1000 * f.rmsd_m);
  else
    std::snprintf(status, sizeof status, "no ellipsoid: %s",
                  std::string(head::to_string(f.status)).c_str());
  text(10, ly + 32, status, "#000000");
  svg << "</svg>\n";
  io::write_file_atomic(stem.string() + ".svg", svg.str());
  write_png(stem.string() + ".png", img);
}

void add_fit_flags(CLI::App* cmd, head::HeadFitOptions& o, std::string& loss,
                   std::vector<std::string>& set) {
  cmd->add_option("--set", set,
                  "KEY=VALUE: any fit option by its name (hemline.head_fit_options() lists them), "
                  "e.g. --set max_points=500");
  cmd->add_option("--generations", o.generations,
                  "Active-CMA-ES generations (thesis: 30; default 30)");
  cmd->add_option("--seed", o.seed, "CMA-ES seed (default 1)");
  cmd->add_flag("--fit-bc", o.fit_bc,
                "Optimise b = c too (beyond the thesis, which keeps the proportion heuristic's)");
  cmd->add_flag("--full", o.full,
                "Then fit all nine parameters (for clouds that cover the back of the head)");
  cmd->add_option("--loss", loss, "squared (thesis, default) or huber");
  cmd->add_option("--min-ncc", o.min_ncc, "Nose match needed (default 0.55)");
}

}  // namespace

int report_head(const fs::path& dir, const task::StudyRun& run) {
  const task::HeadStudySummary s = task::summarize_head_study(run);
  const std::string md = task::to_markdown(s);
  io::write_file_atomic(dir / "results.json", task::to_json(s, run));
  io::write_file_atomic(dir / "table.md", md);
  // Fig. 6.4: RMSD of the visible upper-head points per generation, mean ± SD per head.
  double ymax = 0;
  std::size_t len = 0;
  for (const auto& [k, h] : s.heads) {
    if (k == "all") continue;
    for (std::size_t g = 0; g < h.curve_mean_mm.size(); ++g)
      ymax = std::max(ymax, h.curve_mean_mm[g] + h.curve_sd_mm[g]);
    len = std::max(len, h.curve_mean_mm.size());
  }
  if (len > 1) {
    const double X = static_cast<double>(len - 1), Y = std::ceil(ymax);
    Chart c(0, X, 0, Y);
    c.w = 700;
    c.right = 200;  // legend
    c.img = cv::Mat(c.h, c.w, CV_8UC3, cv::Scalar(255, 255, 255));
    c.title = "RMSD of the visible upper-head points, mean and SD band (Fig. 6.4)";
    c.xlabel = "Active-CMA-ES generation (8 evaluations each)";
    c.ylabel = "RMSD (mm)";
    c.axes(6, 5);
    int i = 0;
    for (const auto& [k, h] : s.heads) {
      if (k == "all" || h.curve_mean_mm.empty()) continue;
      std::vector<cv::Point2d> mean, lo, hi;
      for (std::size_t g = 0; g < h.curve_mean_mm.size(); ++g) {
        mean.emplace_back(static_cast<double>(g), h.curve_mean_mm[g]);
        lo.emplace_back(static_cast<double>(g), h.curve_mean_mm[g] - h.curve_sd_mm[g]);
        hi.emplace_back(static_cast<double>(g), h.curve_mean_mm[g] + h.curve_sd_mm[g]);
      }
      const std::string colour = kColours[i % 6];
      c.band(lo, hi, colour);
      c.line(mean, colour);
      const double ly = Y * (0.95 - 0.08 * i);
      c.line({{X * 1.03, ly}, {X * 1.09, ly}}, colour);
      const auto p = c.at(X * 1.11, ly);
      c.text(p.x, p.y + 4, k + " (" + std::to_string(h.ok) + ")", 11);
      ++i;
    }
    const double ly = Y * (0.95 - 0.08 * i);
    c.line({{X * 1.03, ly}, {X * 1.09, ly}}, "#000000", 1);
    const auto p = c.at(X * 1.11, ly);
    c.text(p.x, p.y + 4, "thesis: 2.61 mm", 11);
    c.line({{0, 2.61}, {X, 2.61}}, "#000000", 1);
    c.save(dir / "figure_6_4");
  }
  std::cout << "\n"
            << md << "\nwrote " << (dir / "results.json").string() << ", "
            << (dir / "table.md").string()
            << (len > 1 ? ", " + (dir / "figure_6_4.{svg,png}").string() : std::string()) << "\n";
  return s.errors;
}

void add_head(CLI::App& app) {
  auto* headcmd = app.add_subcommand("head", "The head's ellipsoid (thesis 6.2.1)");
  headcmd->require_subcommand(1);

  // head fit
  {
    auto* cmd = headcmd->add_subcommand(
        "fit",
        "Fit the head ellipsoid to one frame of a recorded sequence (JSON + Fig. 6.3 views)");
    struct Opts {
      std::string input, out = "out/head-fit", loss = "squared";
      std::vector<std::string> others;
      std::vector<std::string> set;
      int frame = 0;
      std::vector<double> box{-10, -10, 0.02, 10, 10, 10};
      head::HeadFitOptions fit;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("SEQUENCE", o->input, "Recorded sequence directory (hemline-sequence)")
        ->required();
    cmd->add_option(
        "--other-view", o->others,
        "Another camera's sequence (the same --frame) whose head points join the "
        "optimisation; the landmarks come from SEQUENCE (beyond the thesis; repeatable)");
    cmd->add_option("--frame", o->frame, "Frame index (default 0)");
    cmd->add_option("--box", o->box,
                    "The area holding the head: x0 y0 z0 x1 y1 z1 in the world frame (m; "
                    "default: everything 2 cm above the table plane z = 0)")
        ->expected(6);
    cmd->add_option("--out", o->out, "Output directory");
    add_fit_flags(cmd, o->fit, o->loss, o->set);
    cmd->callback([o] {
      o->fit.loss = head::parse_head_loss(o->loss);
      for (const std::string& kv : o->set)
        task::apply_json(o->fit, set_option_json(kv), "--set " + kv);
      const io::SequenceReader seq(o->input);
      require(o->frame >= 0 && static_cast<std::size_t>(o->frame) < seq.size(), "--frame ",
              o->frame, " outside the sequence's ", seq.size(), " frames");
      const Frame frame = seq.frame(static_cast<std::size_t>(o->frame));
      const Eigen::AlignedBox3d box(Eigen::Vector3d(o->box[0], o->box[1], o->box[2]),
                                    Eigen::Vector3d(o->box[3], o->box[4], o->box[5]));
      require(!box.isEmpty(), "--box: every minimum must be below its maximum");
      const Eigen::Vector3d viewpoint = frame.camera.X_world_camera().translation();
      const head::HeadRegion region = head::head_region(frame.cloud, box, o->fit.region_link_m);
      std::vector<Eigen::Vector3d> other_points;
      for (const std::string& other : o->others) {
        const io::SequenceReader oseq(other);
        require(static_cast<std::size_t>(o->frame) < oseq.size(), "--other-view ", other,
                ": --frame ", o->frame, " outside its ", oseq.size(), " frames");
        const auto p = head::head_region(oseq.frame(static_cast<std::size_t>(o->frame)).cloud, box,
                                         o->fit.region_link_m)
                           .points;
        other_points.insert(other_points.end(), p.begin(), p.end());
      }
      const head::HeadFit f = head::fit_head(region, viewpoint, o->fit, other_points);
      const fs::path dir = o->out;
      fs::create_directories(dir);
      json j = fit_json(f);
      j["input"] = o->input;
      j["other_views"] = o->others;
      j["frame"] = o->frame;
      j["region"] = {
          {"in_box", region.in_box}, {"regions", region.regions}, {"second", region.second}};
      io::write_file_atomic(dir / "fit.json", j.dump(1));
      write_fit_figure(dir / "fit", region.points, f, nullptr);
      if (f.ok())
        std::cout << "ellipsoid: a = " << 1000 * f.ellipsoid.a
                  << " mm, b = c = " << 1000 * f.ellipsoid.b
                  << " mm, alpha = " << f.alpha * 180 / kPi << " deg, RMSD " << 1000 * f.rmsd_m
                  << " mm over " << f.upper_points << " upper-head points";
      else
        std::cout << "no ellipsoid (" << head::to_string(f.status) << "): " << f.reason;
      std::cout << "; wrote " << (dir / "fit.json").string() << ", "
                << (dir / "fit.{svg,png}").string() << "\n";
      require(f.ok(), "head fit: ", head::to_string(f.status));
    });
  }

  // head study
  {
    auto* cmd = headcmd->add_subcommand(
        "study", "The head fit on real head scans in the workcell at random placements (6.2.1)");
    struct Opts {
      std::string out = "out/head-study", loss = "squared", shard;
      std::vector<std::string> set;
      task::HeadStudyOptions study;
      int figures = 1;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("--out", o->out, "Output directory");
    cmd->add_option("--placements", o->study.placements, "Placements per head (thesis: 10)");
    cmd->add_option("--heads", o->study.heads,
                    "Heads (default: lee_perry_smith assistive_female assistive_male)");
    cmd->add_option("--first-seed", o->study.first_seed,
                    "Seed of the first placement (default 10001: test seeds; 1-150 are for "
                    "choosing settings)");
    cmd->add_option("--views", o->study.views,
                    "1 (thesis) or 2: a second Kinect sees the head too (with --full: all nine "
                    "parameters)");
    cmd->add_option(
        "--second-azimuth", o->study.second_azimuth_deg,
        "The second Kinect's azimuth about the head (deg, 0 = the first's; default 150)");
    cmd->add_option("--data", o->study.shared_data,
                    "The shared data folder holding the head scans (default $HEMLINE_SHARED_DATA, "
                    "else ../shared/data beside the source tree)");
    cmd->add_option("--figures", o->figures,
                    "Fig. 6.3 views of the first N placements of each head (default 1; 0 = none)");
    cmd->add_flag("--resume", o->study.run.resume,
                  "Keep the trials already in OUT/trials.jsonl (same settings)");
    cmd->add_option("--threads", o->study.run.threads, "Trials run in parallel (default 2)");
    cmd->add_option("--shard", o->shard, "Run only shard K of N of the trials, e.g. 2/3");
    add_fit_flags(cmd, o->study.fit, o->loss, o->set);
    cmd->callback([o] {
      task::HeadStudyOptions so = o->study;
      if (so.shared_data.empty()) so.shared_data = shared_data_dir();
      so.fit.loss = head::parse_head_loss(o->loss);
      for (const std::string& kv : o->set)
        task::apply_json(so.fit, set_option_json(kv), "--set " + kv);
      if (!o->shard.empty()) so.run.shard = task::Shard::parse(o->shard);
      const fs::path dir = o->out;
      fs::create_directories(dir);
      so.run.dir = dir;
      so.run.progress = progress_printer("trial", [](const json& j) {
        std::string line = j["head"].get<std::string>() + " seed " + j["seed"].dump() + ": " +
                           j["status"].get<std::string>();
        if (j["ok"].get<bool>()) {
          char buf[128];
          std::snprintf(buf, sizeof buf, " RMSD %.2f mm (mesh %.2f), a %.1f b %.1f mm",
                        j["rmsd_visible_mm"].get<double>(),
                        j["rmsd_mesh_mm"].is_number() ? j["rmsd_mesh_mm"].get<double>() : NAN,
                        j["a_mm"].get<double>(), j["b_mm"].get<double>());
          line += buf;
        }
        return line;
      });
      const task::StudyRun run = task::run_head_study(so);
      int errors = report_head(dir, run);
      // Fig. 6.3 views of the first placements of each head (the trial run again: it is
      // deterministic in its seed).
      for (const auto& head_name : so.heads)
        for (int p = 0; p < std::min(o->figures, so.placements); ++p) {
          const std::uint64_t seed = so.first_seed + static_cast<std::uint64_t>(p);
          const task::HeadView view = task::head_view(so, head_name, seed);
          const fs::path file = dir / "figures" / (head_name + "-" + std::to_string(seed));
          fs::create_directories(dir / "figures");
          write_fit_figure(file, view.points, view.fit, &view.nose);
        }
      require(errors == 0, errors, " trials failed with an error (see ERROR above and ",
              (dir / "trials.jsonl").string(), ")");
    });
  }
}

}  // namespace hemline::cli
