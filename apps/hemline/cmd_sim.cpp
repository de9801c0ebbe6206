// hemline sim drop: drops a generated garment onto the table (XPBD cloth, module sim) and writes
// the final mesh (PLY + OBJ), a top-view PNG shaded by height with the openings drawn, and a JSON
// with the numbers (openings with their ground-truth loops, max strain, timing).
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/core/hash.hpp"
#include "hemline/io/obj.hpp"
#include "hemline/io/output.hpp"
#include "hemline/io/ply.hpp"
#include "hemline/sim/cloth.hpp"
#include "hemline/sim/garment.hpp"
#include "hemline/sim/script.hpp"
#include "hemline/sim/workcell.hpp"
#include "hemline/task/cap_trial.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct DropOptions {
  std::string garment = "knit_cap";
  unsigned seed = 1;
  std::string out = "out/sim";
  double seconds = 2.0;
  double spacing = 0.02;
  int substeps = 8;
  std::string material = "auto";
  bool self_collision = true;
};

// Top view (x right, y up) of the mesh, 2 px per mm… scaled to fit 640 px; colour by height.
void draw_top(const sim::Garment& g, const std::vector<Eigen::Vector3d>& x, const fs::path& png) {
  Eigen::AlignedBox3d box;
  for (const auto& p : x) box.extend(p);
  const double span = std::max(box.sizes().x(), box.sizes().y());
  const int size = 640;
  const double scale = (size - 40) / std::max(span, 1e-6);
  auto px = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>(20 + (p.x() - box.min().x()) * scale),
                     static_cast<int>(size - 20 - (p.y() - box.min().y()) * scale));
  };
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(40, 40, 40));
  // Painter's order: lowest triangles first.
  std::vector<std::pair<double, int>> order;
  for (std::size_t t = 0; t < g.mesh.triangles.size(); ++t) {
    const auto& f = g.mesh.triangles[t];
    order.emplace_back((x[f[0]].z() + x[f[1]].z() + x[f[2]].z()) / 3, static_cast<int>(t));
  }
  std::sort(order.begin(), order.end());
  const double z0 = box.min().z(), dz = std::max(box.sizes().z(), 1e-6);
  for (const auto& [z, t] : order) {
    const auto& f = g.mesh.triangles[t];
    const cv::Point tri[3] = {px(x[f[0]]), px(x[f[1]]), px(x[f[2]])};
    const int shade = static_cast<int>(90 + 160 * (z - z0) / dz);
    cv::fillConvexPoly(img, tri, 3, cv::Scalar(shade, shade * 0.8, 60), cv::LINE_AA);
  }
  const cv::Scalar colours[] = {{0, 0, 255}, {0, 255, 0}, {255, 128, 0}, {0, 255, 255}};
  for (std::size_t o = 0; o < g.openings.size(); ++o) {
    std::vector<cv::Point> pts;
    for (const int v : g.openings[o].loop) pts.push_back(px(x[v]));
    cv::polylines(img, pts, true, colours[o % 4], 2, cv::LINE_AA);
    cv::putText(img, g.openings[o].name, pts.front() + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX,
                0.45, colours[o % 4], 1, cv::LINE_AA);
  }
  write_png(png, img);
}

void run_drop(const DropOptions& o) {
  const sim::GarmentKind kind = sim::garment_kind(o.garment);
  require(o.seconds > 0 && std::isfinite(o.seconds), "sim drop: --seconds ", o.seconds,
          " must be > 0");
  sim::GarmentOptions go;
  go.spacing = o.spacing;
  const sim::Garment g = sim::make_garment(kind, go);
  sim::ClothMaterial mat;
  if (o.material == "knit" || (o.material == "auto" && (kind == sim::GarmentKind::KnitCap ||
                                                        kind == sim::GarmentKind::Stocking ||
                                                        kind == sim::GarmentKind::LegWarmer)))
    mat = sim::knit_material();
  else if (o.material == "woven" || o.material == "auto")
    mat = sim::woven_material();
  else
    fail("sim drop: --material '", o.material, "' is not one of auto, knit, woven");
  // The garment lies flat (pattern plane = xy) 5 cm above the table, turned by a random angle
  // about z and shifted by up to 2 cm (the seed), then falls.
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159), shift(-0.02, 0.02);
  const Eigen::Isometry3d pose = Eigen::Translation3d(shift(rng), shift(rng), 0.05) *
                                 Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ());
  TriangleMesh start = g.mesh;
  const Eigen::Vector3d centre = g.mesh.bounds().center();
  for (auto& v : start.vertices) v = pose * (v - Eigen::Vector3d(centre.x(), centre.y(), 0));
  sim::ClothOptions co;
  co.substeps = o.substeps;
  co.self_collision_distance = o.self_collision ? sim::self_collision_distance_for(g.mesh) : 0.0;
  sim::Cloth cloth(start, mat, co);
  cloth.add_collider(sim::PlaneShape{Eigen::Vector3d::UnitZ(), 0.0});
  const int steps = static_cast<int>(std::lround(o.seconds * 240));
  const auto t0 = std::chrono::steady_clock::now();
  sim::StepReport r;
  for (int s = 0; s < steps; ++s) {
    r = cloth.step(1.0 / 240);
    require(r.finite, "sim drop: the state became non-finite at step ", s);
    if (s % 48 == 0) std::cerr << "\rsim: " << s << "/" << steps << " steps" << std::flush;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << "\rsim: " << steps << "/" << steps << " steps\n";
  const fs::path dir = o.out;
  fs::create_directories(dir);
  const TriangleMesh final_mesh = cloth.mesh();
  io::write_ply(dir / (o.garment + ".ply"), final_mesh);
  io::write_obj(dir / (o.garment + ".obj"), final_mesh);
  draw_top(g, cloth.positions(), dir / (o.garment + ".png"));
  json openings = json::array();
  for (const auto& op : g.openings) openings.push_back({{"name", op.name}, {"loop", op.loop}});
  const json j = {{"garment", o.garment},
                  {"seed", o.seed},
                  {"particles", final_mesh.vertices.size()},
                  {"triangles", final_mesh.triangles.size()},
                  {"simulated_s", o.seconds},
                  {"wall_s", wall},
                  {"real_time_factor", o.seconds / wall},
                  {"max_strain", cloth.max_strain()},
                  {"openings", openings}};
  io::write_file_atomic(dir / (o.garment + ".json"), j.dump(2) + "\n");
  std::cout << o.garment << ": " << final_mesh.vertices.size() << " particles, "
            << g.openings.size() << " openings, " << o.seconds << " s simulated in " << wall
            << " s (" << o.seconds / wall << "x real time), max strain " << cloth.max_strain()
            << "; wrote " << (dir / (o.garment + ".{ply,obj,png,json}")).string() << "\n";
}

struct RecordCliOptions {
  std::string scene, script, out = "out/sim-record";
  double fps = 0;
  std::uint64_t seed = 0;
  bool resume = false;
  int preview_every = 10;
};

struct CapBatchOptions {
  int episodes = 0;
  task::StudyOptions run;
  std::uint64_t seed = 0;
  std::string out = "out/cap-episodes";
  std::string shard;
};

// A batch of random cap episodes (task::run_cap_study) through the study runner: OUT/
// {settings.json, trials.jsonl} as it runs (--resume continues it), then OUT/episodes.csv and
// the outcome counts.
void run_cap_batch(const CapBatchOptions& o) {
  require(o.episodes > 0, "--episodes ", o.episodes, " must be > 0");
  const fs::path dir(o.out);
  fs::create_directories(dir);
  task::StudyOptions so = o.run;
  so.dir = dir;
  if (!o.shard.empty()) so.shard = task::Shard::parse(o.shard);
  so.progress = [](const task::StudyProgress& p) {
    std::cerr << "\rcap: " << p.done << " / " << p.total << " episodes, "
              << task::format_duration(p.elapsed_s);
    if (p.eta_s >= 0 && p.done < p.total)
      std::cerr << ", ~" << task::format_duration(p.eta_s) << " left";
    if (p.last && !p.last->ok())
      std::cerr << "\ncap: episode " << p.last->index << ": ERROR " << p.last->error << "\n";
    std::cerr << std::flush;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const task::StudyRun run = task::run_cap_study(o.seed, o.episodes, so);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << "\n";
  int kept = 0;
  for (const auto& t : run.trials) kept += t.kept;
  json j = json::parse(report_cap(dir, o.seed, o.episodes, run));
  j["run_now"] = static_cast<int>(run.trials.size()) - kept;
  j["wall_s"] = wall;
  std::cout << j.dump() << "\n";
  require(j["errors"].get<int>() == 0, j["errors"].get<int>(),
          " episodes failed with an error (see ", (dir / "trials.jsonl").string(), ")");
}

void run_record(const RecordCliOptions& o) {
  const sim::SceneDescription scene =
      o.scene.empty() ? sim::default_scene() : sim::read_scene(o.scene);
  sim::Script script = o.script.empty() ? sim::default_pickup_script() : sim::read_script(o.script);
  if (o.fps != 0) {
    require(o.fps > 0 && o.fps <= 60, "--fps ", o.fps, " must lie in (0, 60]");
    script.fps = o.fps;
  }
  sim::Workcell cell(scene, o.seed);
  sim::RecordOptions ro;
  ro.seed = o.seed;
  ro.resume = o.resume;
  // What made the recording, for --resume: the files and their contents.
  auto file_of = [](const std::string& path) -> json {
    if (path.empty()) return "built-in";
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return json{{"path", path}, {"fnv1a", fnv1a(ss.str())}};
  };
  ro.settings = json{{"scene", file_of(o.scene)}, {"script", file_of(o.script)}}.dump();
  ro.preview_every = o.preview_every;
  const auto t0 = std::chrono::steady_clock::now();
  ro.progress = [&](int frames, double t, double total) {
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "\rrecord: frame " << frames << ", " << std::fixed << std::setprecision(2) << t
              << " / ~" << total << " s simulated, " << wall << " s wall" << std::flush;
  };
  const sim::RecordSummary s = sim::record_sequence(cell, script, o.out, ro);
  std::cerr << "\n";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& e : s.events) std::cerr << "record: " << e << "\n";
  std::cout << "recorded " << s.frames << " frames (" << s.resumed << " already present) of "
            << s.sim_time << " s simulated in " << wall << " s to " << o.out
            << " (sequence.json, record.json, *_preview.png)\n";
}

}  // namespace

void add_sim(CLI::App& app) {
  auto* sim = app.add_subcommand(
      "sim", "The simulated workcell: cloth physics (XPBD), robot, virtual Kinect");
  sim->require_subcommand(1);
  auto* drop = sim->add_subcommand("drop", "Drop a generated garment onto the table");
  auto o = std::make_shared<DropOptions>();
  drop->add_option("--garment", o->garment,
                   "knit_cap (default), stocking, leg_warmer, pants, sweater, glove");
  drop->add_option("--seed", o->seed, "Pose seed (default 1)");
  drop->add_option("--out", o->out, "Output directory (default out/sim)");
  drop->add_option("--seconds", o->seconds, "Simulated time (default 2)");
  drop->add_option("--spacing", o->spacing, "Particle spacing in m (default 0.02)");
  drop->add_option("--substeps", o->substeps, "XPBD substeps per 1/240 s step (default 8)");
  drop->add_option("--material", o->material, "auto (default), knit, woven");
  drop->add_flag("!--no-self-collision", o->self_collision, "Switch self-collision off");
  drop->callback([o] { run_drop(*o); });

  auto* cap = sim->add_subcommand(
      "cap", "Pull a knit cap over an ellipsoid head; report the outcome (thesis 6.3)");
  auto cs = std::make_shared<task::CapTaskSettings>();
  auto json_out = std::make_shared<std::string>();
  // The defaults shown are CapTaskSettings'.
  auto shown = [](double v) {
    std::ostringstream text;
    text << " (default " << v << ")";
    return text.str();
  };
  cap->add_option("--grip", cs->grip_force,
                  "Max holding force per grasp in N" + shown(cs->grip_force));
  cap->add_option("--friction", cs->friction, "Cap-head friction mu_s" + shown(cs->friction));
  cap->add_option("--depth", cs->pull_depth,
                  "Rim depth below the crown in m" + shown(cs->pull_depth));
  cap->add_option("--tilt", cs->tilt, "Firmness-test tilt in rad" + shown(cs->tilt));
  cap->add_option("--json", *json_out, "Write the episode as JSON to this file");
  auto batch = std::make_shared<CapBatchOptions>();
  cap->add_option("--episodes", batch->episodes,
                  "Run N random 7 s episodes in parallel instead (grip, friction, depth drawn "
                  "per episode; resumable)");
  cap->add_option("--threads", batch->run.threads,
                  "Threads for --episodes" + shown(batch->run.threads));
  cap->add_option("--seed", batch->seed, "Seed of the --episodes settings (default 0)");
  cap->add_option(
      "--out", batch->out,
      "Directory of --episodes: settings.json, trials.jsonl, episodes.csv, summary.json "
      "(default out/cap-episodes)");
  cap->add_flag("--resume", batch->run.resume,
                "--episodes: keep the episodes already in OUT/trials.jsonl (same seed)");
  cap->add_option("--shard", batch->shard, "--episodes: run only shard K of N, e.g. 2/3");
  cap->callback([cs, json_out, batch] {
    if (batch->episodes != 0) {
      run_cap_batch(*batch);
      return;
    }
    const json j = json::parse(task::to_json(task::run_cap_on_head(*cs)));
    std::cout << j.dump() << "\n";
    if (!json_out->empty()) io::write_file_atomic(*json_out, j.dump(2) + "\n");
  });

  auto* rec = sim->add_subcommand(
      "record",
      "Run a scripted workcell episode and record it with the virtual Kinect (sequence format)");
  auto ro = std::make_shared<RecordCliOptions>();
  rec->add_option("scene", ro->scene, "Scene JSON (default: the built-in workcell scene)");
  rec->add_option("--script", ro->script,
                  "Actions JSON (default: the left hand picks the knit cap up by its rim)");
  rec->add_option("--out", ro->out, "Output directory (default out/sim-record)");
  rec->add_option("--fps", ro->fps, "Frames per second (default: the script's, else 10)");
  rec->add_option("--seed", ro->seed, "Scene and noise seed (default 0)");
  rec->add_option("--preview-every", ro->preview_every,
                  "Write a preview PNG every n frames (default 10, 0 = none)");
  rec->add_flag("--resume", ro->resume,
                "Continue an interrupted recording (re-simulates, writes the missing frames)");
  rec->callback([ro] { run_record(*ro); });
}

std::string report_cap(const fs::path& dir, std::uint64_t seed, int episodes,
                       const task::StudyRun& run) {
  const task::CapSummary c = task::summarize_cap(run);
  io::write_file_atomic(dir / "episodes.csv", task::cap_episodes_csv(seed, run));
  const json j = {{"episodes", episodes},
                  {"errors", c.errors},
                  {"simulated_s_per_episode", 7.0},
                  {"outcomes", c.outcomes},
                  {"csv", "episodes.csv"}};
  io::write_file_atomic(dir / "summary.json", j.dump(1) + "\n");
  return j.dump();
}

}  // namespace hemline::cli
