#include "hemline/detect/look.hpp"

#include <cmath>

#include "hemline/core/error.hpp"
#include "hemline/vision/depth_edges.hpp"

namespace hemline::detect {

void LookOptions::validate(const std::string& who) const {
  require(average_frames >= 1, who, ": average_frames = ", average_frames, " must be >= 1");
  require(consensus_frames >= 1, who, ": consensus_frames = ", consensus_frames, " must be >= 1");
  require(std::isfinite(agreement_m) && agreement_m > 0, who, ": agreement ", agreement_m,
          " m must be > 0");
}

Look look(const std::vector<LookView>& views, const HeldOptions& options, const LookOptions& lo,
          BoundaryGraspPlanner* planner,
          const std::function<bool(const BoundaryGrasp&)>& feasible) {
  lo.validate("look");
  require(views.size() >= static_cast<std::size_t>(lo.average_frames), "look: ", views.size(),
          " views, but each detection averages ", lo.average_frames, " frames");
  Look out;
  vision::DepthAverager avg(lo.average_frames);
  std::vector<int> ok;  // frames with a detection
  std::vector<std::vector<Eigen::Vector3d>> loops;
  for (std::size_t k = 0; k < views.size(); ++k) {
    const LookView& view = views[k];
    avg.add(view.depth);
    if (k + 1 < static_cast<std::size_t>(lo.average_frames)) continue;
    HeldOptions ho = options;
    if (view.roi) ho.roi = view.roi;
    if (view.max_depth_m) ho.max_depth_m = *view.max_depth_m;
    Look::Frame& f = out.frames.emplace_back();
    f.detection =
        detect_held(avg.mean(), view.camera, ho, view.exclude.size() > 0 ? &view.exclude : nullptr);
    if (f.detection.status != HeldStatus::Ok) continue;
    for (const auto& l : loops)
      f.agreement_m.push_back(loop_disagreement_m(f.detection.abcm_points, l));
    ok.push_back(static_cast<int>(out.frames.size()) - 1);
    loops.push_back(f.detection.abcm_points);
  }
  out.found = static_cast<int>(ok.size());
  out.answer = static_cast<int>(out.frames.size()) - 1;
  if (ok.empty()) return out;
  const LookAnswer a = look_answer(loops, lo.agreement_m, lo.consensus_frames);
  out.answer = ok[static_cast<std::size_t>(a.index)];
  for (int i : a.agreeing) out.agreeing.push_back(ok[static_cast<std::size_t>(i)]);
  if (planner) {
    planner->reset();
    for (int i : a.agreeing)
      out.grasp = planner->update(loops[static_cast<std::size_t>(i)], feasible);
  }
  return out;
}

}  // namespace hemline::detect
