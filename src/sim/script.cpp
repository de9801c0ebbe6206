#include "hemline/sim/script.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/core/hash.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/json.hpp"
#include "hemline/io/output.hpp"
#include "hemline/io/sequence.hpp"

namespace hemline::sim {
namespace {

using io::strict::check_keys;
using io::strict::get_array;
using io::strict::get_number;
using io::strict::get_string;
using io::strict::get_vec3;
using io::strict::json;

double positive(const json& j, const char* key, double fallback, const std::string& where) {
  if (!j.contains(key)) return fallback;
  const double d = get_number(j, key, where);
  require(d > 0, where, ": '", key, "' = ", d, " must be > 0");
  return d;
}

// The noise seed of frame `frame` of a recording seeded `seed`.
std::uint64_t frame_seed(std::uint64_t seed, std::uint64_t frame) {
  return splitmix64(seed * 0x9e3779b97f4a7c15ULL + frame +
                    (0x632be59bd9b4e019ULL - 0x9e3779b97f4a7c15ULL));
}

// Colour for an id (labels preview).
Rgb8 id_color(std::uint32_t id) {
  if (id == 0) return Rgb8{0, 0, 0};
  std::uint32_t h = id * 2654435761U;
  return Rgb8{static_cast<std::uint8_t>(60 + (h >> 8) % 196),
              static_cast<std::uint8_t>(60 + (h >> 16) % 196),
              static_cast<std::uint8_t>(60 + (h >> 24) % 196)};
}

void write_preview(const std::filesystem::path& path, const KinectCapture& c) {
  const int W = c.frame.color.width(), H = c.frame.color.height();
  ColorImage out(3 * W, H);
  const ColorImage depth = io::colorize_depth(c.frame.depth);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      out(u, v) = c.frame.color(u, v);
      out(W + u, v) = depth(u, v);
      out(2 * W + u, v) = id_color(c.truth.object_id(u, v));
    }
  io::write_color_png(path, out);
}

std::string frame_stem(int k) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", k);
  return buf;
}

}  // namespace

double Script::nominal_duration() const {
  double t = 0;
  for (const auto& a : actions) t += a.duration;
  return t;
}

Script parse_script(const std::string& text, const std::string& source) {
  const json j = io::strict::parse_json(text, source);
  check_keys(j, {"fps", "actions"}, source);
  Script s;
  s.source = source;
  if (j.contains("fps")) {
    s.fps = get_number(j, "fps", source);
    require(s.fps > 0 && s.fps <= 60, source, ": fps ", s.fps, " must lie in (0, 60]");
  }
  const json& a = io::strict::need(j, "actions", source);
  require(a.is_array(), source, ": 'actions' must be an array");
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string w = to_message(source, ": actions[", i, "]");
    const json& x = a[i];
    require(x.is_object(), w, ": expected a JSON object");
    const std::string kind = get_string(x, "action", w);
    ScriptAction act;
    if (kind == "wait") {
      check_keys(x, {"action", "duration"}, w);
      act.kind = ScriptAction::Kind::Wait;
      act.duration = positive(x, "duration", 0, w);
      require(act.duration > 0, w, ": a wait needs 'duration' > 0");
    } else if (kind == "posture") {
      check_keys(x, {"action", "hand", "posture", "duration"}, w);
      act.kind = ScriptAction::Kind::Posture;
      act.hand = robot::parse_hand(get_string(x, "hand", w));
      act.posture = robot::parse_posture(get_string(x, "posture", w));
      act.duration = positive(x, "duration", 0.3, w);
    } else if (kind == "move") {
      check_keys(
          x, {"action", "hand", "duration", "position", "garment_point", "approach", "orientation"},
          w);
      act.kind = ScriptAction::Kind::Move;
      act.hand = robot::parse_hand(get_string(x, "hand", w));
      act.duration = positive(x, "duration", 1.0, w);
      require(x.contains("position") != x.contains("garment_point"), w,
              ": a move needs exactly one of 'position' and 'garment_point'");
      if (x.contains("position")) {
        act.position = get_vec3(x, "position", w);
      } else {
        const json& g = x.at("garment_point");
        check_keys(g, {"garment", "opening", "offset"}, w + ".garment_point");
        act.garment = get_string(g, "garment", w + ".garment_point");
        if (g.contains("opening")) act.opening = get_string(g, "opening", w + ".garment_point");
        if (g.contains("offset")) act.offset = get_vec3(g, "offset", w + ".garment_point");
      }
      if (x.contains("approach")) act.approach = get_vec3(x, "approach", w);
      if (x.contains("orientation")) act.orientation = get_vec3(x, "orientation", w);
      robot::grasp_pose(Eigen::Vector3d::Zero(), act.approach, act.orientation);  // checks the axes
    } else {
      fail(w, ": unknown action '", kind, "'; allowed: wait, move, posture");
    }
    s.actions.push_back(act);
  }
  return s;
}

Script read_script(const std::filesystem::path& path) {
  return parse_script(io::strict::read_text_file(path, "script file"), path.string());
}

Script default_pickup_script(const std::string& garment, robot::Hand hand) {
  Script s;
  auto action = [&](ScriptAction::Kind kind, double duration) {
    ScriptAction a;
    a.kind = kind;
    a.hand = hand;
    a.duration = duration;
    return a;
  };
  auto wait = [&](double d) { return action(ScriptAction::Kind::Wait, d); };
  auto posture = [&](robot::HandPosture p, double d) {
    ScriptAction a = action(ScriptAction::Kind::Posture, d);
    a.posture = p;
    return a;
  };
  auto move = [&](double dz, double d) {
    ScriptAction a = action(ScriptAction::Kind::Move, d);
    a.garment = garment;
    a.opening = "rim";
    a.offset = Eigen::Vector3d(0, 0, dz);
    a.approach = Eigen::Vector3d(0, 0, -1);
    a.orientation = Eigen::Vector3d(0, 1, 0);
    return a;
  };
  s.actions = {wait(0.4),        posture(robot::HandPosture::PreGrasp, 0.1),
               move(0.05, 1.5),  // pre-grasp: d_pre = 5 cm above (thesis 4.3.1)
               move(0.004, 0.8), posture(robot::HandPosture::Grasp, 0.3),
               move(0.35, 2.0),  posture(robot::HandPosture::PostGrasp, 1.0)};
  return s;
}

RecordSummary record_sequence(Workcell& cell, const Script& script,
                              const std::filesystem::path& dir, const RecordOptions& opt) {
  require(script.fps > 0 && script.fps <= 60, script.source, ": fps must lie in (0, 60]");
  const Camera& camera = cell.kinect().camera();
  // The settings record: a resume continues only a recording made the same way.
  json settings = io::strict::parse_json(opt.settings, "record_sequence: settings");
  require(settings.is_object(), "record_sequence: settings must be a JSON object");
  settings["seed"] = opt.seed;
  settings["fps"] = script.fps;
  settings["scene_source"] = cell.scene().source;
  settings["script_source"] = script.source;
  const std::filesystem::path record = dir / "recording.json";
  if (opt.resume && io::is_sequence_dir(dir)) {
    require(std::filesystem::exists(record), record.string(),
            ": missing, so what made this recording is unknown; record again without --resume");
    const json kept = io::strict::parse_json(io::strict::read_text_file(record, "recording record"),
                                             record.string());
    for (const auto& [k, v] : settings.items())
      require(kept.contains(k) && kept[k] == v, record.string(),
              ": the recording was made with "
              "another '",
              k, "' (", kept.contains(k) ? kept[k].dump() : std::string("none"),
              ", this run: ", v.dump(), "); give the same scene, script, --seed and --fps");
  }
  io::SequenceWriter writer(dir, camera, opt.resume);
  if (!opt.resume || writer.size() == 0) io::write_file_atomic(record, settings.dump(1) + "\n");
  RecordSummary sum;
  sum.resumed = static_cast<int>(writer.size());
  const double frame_dt = 1.0 / script.fps;
  const double total = script.nominal_duration();
  int frame = 0;
  double next_frame = cell.time();
  std::vector<std::string> pending;  // events since the last frame
  KinectCapture cap;
  auto record_frame = [&]() {
    if (frame >= sum.resumed) {
      cell.capture(frame_seed(opt.seed, static_cast<std::uint64_t>(frame)), cap);
      const std::string stem = frame_stem(static_cast<int>(writer.size()));
      io::write_label_png(dir / (stem + "_objects.png"), cap.truth.object_id);
      io::write_label_png(dir / (stem + "_elements.png"), cap.truth.element_id);
      io::write_label_png(dir / (stem + "_parts.png"), cap.truth.part_id);
      json meta = json::parse(cell.state_json());
      meta["labels"] = {{"objects", stem + "_objects.png"},
                        {"elements", stem + "_elements.png"},
                        {"parts", stem + "_parts.png"}};
      meta["events"] = pending;
      writer.append(cap.frame, meta.dump());
      if (opt.preview_every > 0 && frame % opt.preview_every == 0)
        write_preview(dir / (stem + "_preview.png"), cap);
    }
    pending.clear();
    ++frame;
    next_frame += frame_dt;
    if (opt.progress) opt.progress(frame, cell.time(), total);
  };
  auto advance_to = [&](double t_end) {
    while (cell.time() < t_end - 1e-9) {
      if (cell.time() >= next_frame - 1e-9) record_frame();
      // Workcell::step splits this into control steps.
      cell.step(std::max(std::min(t_end, next_frame) - cell.time(), 1e-6));
    }
  };
  auto event = [&](const std::string& e) {
    const std::string s = to_message("t = ", cell.time(), " s: ", e);
    pending.push_back(s);
    sum.events.push_back(s);
  };
  for (const ScriptAction& a : script.actions) {
    switch (a.kind) {
      case ScriptAction::Kind::Wait:
        advance_to(cell.time() + a.duration);
        break;
      case ScriptAction::Kind::Posture:
        cell.robot().set_posture(a.hand, a.posture);
        advance_to(cell.time() + a.duration);
        break;
      case ScriptAction::Kind::Move: {
        const Eigen::Vector3d p =
            a.position ? *a.position : cell.garment_point(a.garment, a.opening) + a.offset;
        const robot::MotionResult r = cell.robot().move_hand(
            a.hand, robot::grasp_pose(p, a.approach, a.orientation), a.duration);
        if (!r.accepted) {
          event(to_message(to_string(a.hand), " hand: move refused: ", r.message));
          break;
        }
        const double t_end = cell.time() + a.duration;
        advance_to(t_end);
        while (cell.robot().hand_moving(a.hand)) advance_to(cell.time() + Workcell::kControlStep);
        if (!cell.robot().motion_error(a.hand).empty())
          event(to_message(to_string(a.hand),
                           " hand: motion stopped: ", cell.robot().motion_error(a.hand)));
        break;
      }
    }
  }
  if (cell.time() >= next_frame - 1e-9) record_frame();
  sum.frames = static_cast<int>(writer.size());
  sum.sim_time = cell.time();
  sum.final_state_json = cell.state_json();
  json out = {{"frames", sum.frames},
              {"resumed", sum.resumed},
              {"sim_time_s", sum.sim_time},
              {"fps", script.fps},
              {"script", script.source},
              {"events", sum.events},
              {"final_state", json::parse(sum.final_state_json)}};
  io::write_file_atomic(dir / "record.json", out.dump(2) + "\n");
  return sum;
}

}  // namespace hemline::sim
