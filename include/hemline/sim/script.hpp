// Scripted runs of the workcell and their recording (`hemline sim record`): a JSON list of robot
// actions executed one after the other while the virtual Kinect records at a fixed rate into the
// foundation's sequence format (io/sequence.hpp).
//
//   {"fps": 10,
//    "actions": [
//      {"action": "wait", "duration": 0.5},
//      {"action": "posture", "hand": "left", "posture": "pre_grasp", "duration": 0.3},
//      {"action": "move", "hand": "left", "duration": 2.0,
//       "position": [x, y, z]                       // or:
//       "garment_point": {"garment": "cap", "opening": "rim", "offset": [0, 0, 0.05]},
//       "approach": [0, 0, -1], "orientation": [0, 1, 0]}]}
//
// A move starts at the current hand pose and blocks until the hand arrives (or its path is
// blocked); a goal the arm cannot reach is refused — the arm stays put, the event is recorded
// and the script goes on. "garment_point" is the centroid of the opening's particles (or of the
// whole garment without "opening") when the action starts, plus the offset. Postures hold for
// `duration` (default 0.3 s). Unknown keys and actions are errors that list the allowed ones.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hemline/sim/workcell.hpp"

namespace hemline::sim {

struct ScriptAction {
  enum class Kind { Wait, Move, Posture };
  Kind kind = Kind::Wait;
  robot::Hand hand = robot::Hand::Left;
  double duration = 0;
  std::optional<Eigen::Vector3d> position;
  std::string garment, opening;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach{0, 0, -1}, orientation{1, 0, 0};
  robot::HandPosture posture = robot::HandPosture::PreGrasp;
};

struct Script {
  double fps = 10;
  std::vector<ScriptAction> actions;
  std::string source = "<default script>";
  /// Total of the durations (the sim time of the script if every move arrives on time).
  double nominal_duration() const;
};

/// @throws InvalidArgument for malformed JSON, unknown keys/actions/hands/postures, durations ≤ 0,
///   fps outside (0, 60], or a move with neither or both of position and garment_point.
Script parse_script(const std::string& json_text, const std::string& source);
Script read_script(const std::filesystem::path& path);
/// One hand picks the knit cap up by its rim (thesis 4.3.1): pre-grasp 5 cm above the rim's
/// middle, grasp, lift 35 cm, post-grasp posture, hold.
Script default_pickup_script(const std::string& garment = "cap",
                             robot::Hand hand = robot::Hand::Left);

struct RecordOptions {
  std::uint64_t seed = 0;  ///< noise seed of frame k: splitmix(seed, k)
  bool resume = false;     ///< continue DIR: re-simulate (deterministic), write only new frames
  /// What made the recording (a JSON object: scene, script, seed, fps, …), kept in
  /// DIR/recording.json; a resume refuses a recording whose record differs (naming the key) or
  /// has none. The seed and fps are added to it here.
  std::string settings = "{}";
  int preview_every = 10;  ///< a preview PNG every n frames (and of the last); 0 = none
  /// Called after every frame: (frames written or skipped, sim time, nominal total time).
  std::function<void(int, double, double)> progress;
};

struct RecordSummary {
  int frames = 0;                   ///< frames in the sequence at the end
  int resumed = 0;                  ///< of those, already present before
  double sim_time = 0;              ///< s
  std::vector<std::string> events;  ///< refused or blocked motions, with their time
  std::string final_state_json;
};

/// Runs `script` on `cell` (from its current state) and records every 1/fps s: the Kinect frame
/// (cloud, colour, depth; labels as 16-bit PNGs `K_objects.png`, `K_elements.png`,
/// `K_parts.png` named in the frame's meta, which also holds Workcell::state_json() and the
/// events since the last frame), previews (`K_preview.png`: colour | depth | object ids) and at
/// the end record.json (the summary).
/// @throws InvalidArgument if DIR holds a sequence and resume is false, or on I/O errors.
RecordSummary record_sequence(Workcell& cell, const Script& script,
                              const std::filesystem::path& dir, const RecordOptions& options = {});

}  // namespace hemline::sim
