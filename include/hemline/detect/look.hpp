// The look (thesis 4.3.2–4.3.3 over several frames): a garment held up before the camera seen in
// consecutive depth frames. Each detection runs on the motion-aware mean depth of the last
// `average_frames` frames (vision::DepthAverager) in that frame's region of interest, with the
// robot's own pixels excluded (the self-filter's mask, filter/self_filter.hpp); the look's answer
// is the frame most of the frames that found an opening agree with, when at least
// `consensus_frames` do (look_answer), else the latest of them; the boundary grasp planner
// (4.3.3) is fed the frames that agree with the answer, in order. `hemline detect held` and the
// held-up trial (task/held_trial.hpp) both look through this one function.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hemline/core/camera.hpp"
#include "hemline/core/image.hpp"
#include "hemline/detect/grasp.hpp"
#include "hemline/detect/held.hpp"

namespace hemline::detect {

/// One depth frame of a look and where to search it.
struct LookView {
  DepthImage depth;  ///< this frame's metric depth (the look averages)
  Camera camera;
  std::optional<PixelBox> roi;  ///< the detector's region of interest (else HeldOptions::roi)
  /// Edge pixels beyond this depth are dropped (else HeldOptions::max_depth_m); 0 = no limit.
  std::optional<double> max_depth_m;
  BinaryImage exclude;  ///< pixels not to detect on (the robot's own); empty = none
};

struct LookOptions {
  /// Each detection on the motion-aware mean of this many frames ending at it: a look of n
  /// detections takes average_frames − 1 + n views, the first average_frames − 1 only averaged.
  int average_frames = 4;
  /// Two frames agree when loop_disagreement_m of their 1 cm points is at most this.
  double agreement_m = 0.02;
  /// The consensus outvotes the latest frame when at least this many frames (the answer
  /// included) agree with it (3 of 4: a majority).
  int consensus_frames = 3;
  /// @throws InvalidArgument naming `who` for average_frames or consensus_frames < 1, or an
  ///   agreement that is not finite and > 0.
  void validate(const std::string& who) const;
};

struct Look {
  struct Frame {
    HeldDetection detection;
    /// loop_disagreement_m with each earlier frame of the look that found an opening, in order
    /// (empty for a frame that found none)
    std::vector<double> agreement_m;
  };
  std::vector<Frame> frames;  ///< one per detection (views from average_frames − 1 on)
  /// The frame to act on: the answer among those that found an opening, else the last frame.
  int answer = -1;
  /// The frames (indices into `frames`) that agree with the answer, itself included, in order;
  /// empty when no frame found an opening.
  std::vector<int> agreeing;
  int found = 0;  ///< frames that found an opening
  /// The planner's grasp after the agreeing frames (when a planner was given and some agree).
  std::optional<BoundaryGrasp> grasp;
};

/// Looks: detects in each view from average_frames − 1 on, chooses the answer and, given a
/// planner, plans the boundary grasp (the planner is reset first; `feasible` as in
/// BoundaryGraspPlanner::update).
/// @throws InvalidArgument for fewer than average_frames views, views of different sizes, bad
///   options, and what detect_held throws.
Look look(const std::vector<LookView>& views, const HeldOptions& options,
          const LookOptions& look_options, BoundaryGraspPlanner* planner = nullptr,
          const std::function<bool(const BoundaryGrasp&)>& feasible = {});

}  // namespace hemline::detect
