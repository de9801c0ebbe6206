// pybind11 bindings of hemline's policy search (thesis chapter 6): Active-CMA-ES ask/tell, the
// k-NN surrogate variant, B-splines, the toy problem and the Figure 6.8 study, head-centric frames.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "hemline/core/error.hpp"
#include "hemline/head/coordinates.hpp"
#include "hemline/head/policy_path.hpp"
#include "hemline/policy/bspline.hpp"
#include "hemline/policy/study.hpp"
#include "hemline/task/policy_study.hpp"

namespace py = pybind11;
using namespace hemline;
using namespace hemline::policy;

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

CmaesOptions cmaes_options(int population, bool active, std::uint64_t seed, long max_evaluations,
                           double target, std::optional<std::pair<Vector, Vector>> bounds) {
  CmaesOptions o;
  o.population = population;
  o.active = active;
  o.seed = seed;
  o.max_evaluations = max_evaluations;
  o.target = target;
  if (bounds) o.bounds = Bounds{bounds->first, bounds->second};
  return o;
}

py::dict variant_result(const VariantResult& r) {
  py::dict d;
  d["panel"] = r.variant.panel;
  d["label"] = r.variant.label;
  d["key"] = r.variant.key();
  d["solved_after"] = r.solved_after;
  d["solved_share"] = r.solved_share;
  d["median_episodes"] = r.median_episodes;
  std::vector<int> episodes;
  std::vector<bool> solved;
  for (const auto& s : r.sessions) {
    episodes.push_back(s.episodes);
    solved.push_back(s.solved);
  }
  d["episodes"] = episodes;
  d["solved"] = solved;
  return d;
}

}  // namespace

void bind_policy(py::module_& m) {
  py::enum_<StopReason>(m, "StopReason")
      .value("none", StopReason::None)
      .value("target", StopReason::TargetReached)
      .value("max_evaluations", StopReason::MaxEvaluations)
      .value("max_generations", StopReason::MaxGenerations)
      .value("tolfun", StopReason::TolFun)
      .value("tolx", StopReason::TolX)
      .value("tolupsigma", StopReason::TolUpSigma)
      .value("stagnation", StopReason::Stagnation)
      .value("condition", StopReason::ConditionCov)
      .value("noeffectaxis", StopReason::NoEffectAxis)
      .value("noeffectcoord", StopReason::NoEffectCoord)
      .value("nonfinite_generation", StopReason::NonFiniteGeneration);

  py::class_<Cmaes>(m, "Cmaes", "Active-CMA-ES with ask/tell (thesis 6.1.2)")
      .def(py::init([](const Vector& x0, double sigma0, int population, bool active,
                       std::uint64_t seed, long max_evaluations, double target,
                       std::optional<std::pair<Vector, Vector>> bounds) {
             return Cmaes(x0, sigma0,
                          cmaes_options(population, active, seed, max_evaluations, target, bounds));
           }),
           py::arg("x0"), py::arg("sigma0"), py::arg("population") = 0, py::arg("active") = true,
           py::arg("seed") = 1, py::arg("max_evaluations") = 0, py::arg("target") = -inf,
           py::arg("bounds") = py::none())
      .def("ask", &Cmaes::ask, py::arg("count") = 0)
      .def(
          "tell", [](Cmaes& es, const std::vector<double>& v) { es.tell(v); }, py::arg("values"))
      .def(
          "keep", [](Cmaes& es, const std::vector<int>& idx, bool biased) { es.keep(idx, biased); },
          py::arg("indices"), py::arg("biased") = true)
      .def_property_readonly("stop", &Cmaes::stop)
      .def_property_readonly("mean", &Cmaes::mean)
      .def_property_readonly("sigma", &Cmaes::sigma)
      .def_property_readonly("covariance", &Cmaes::covariance)
      .def_property_readonly("evaluations", &Cmaes::evaluations)
      .def_property_readonly("generations", &Cmaes::generations)
      .def_property_readonly("best_value", &Cmaes::best_value)
      .def_property_readonly("best_x", &Cmaes::best_x)
      .def_property_readonly("population", [](const Cmaes& es) { return es.parameters().lambda; });

  py::class_<SurrogateCmaes>(m, "SurrogateCmaes",
                             "Active-CMA-ES with k-NN pre-selection / replacement (thesis 6.1.2)")
      .def(py::init([](const Vector& x0, double sigma0, int preselect, double replace_share, int k,
                       int population, std::uint64_t seed,
                       std::optional<std::pair<Vector, Vector>> bounds) {
             SurrogateOptions so;
             so.preselect = preselect;
             so.replace_share = replace_share;
             so.k = k;
             return SurrogateCmaes(x0, sigma0,
                                   cmaes_options(population, true, seed, 0, -inf, bounds), so);
           }),
           py::arg("x0"), py::arg("sigma0"), py::arg("preselect") = 60,
           py::arg("replace_share") = 0.0, py::arg("k") = 2, py::arg("population") = 0,
           py::arg("seed") = 1, py::arg("bounds") = py::none())
      .def("ask", &SurrogateCmaes::ask)
      .def("tell", [](SurrogateCmaes& es, const std::vector<double>& v) { es.tell(v); })
      .def_property_readonly("stop", &SurrogateCmaes::stop)
      .def_property_readonly("mean", &SurrogateCmaes::mean)
      .def_property_readonly("evaluations", &SurrogateCmaes::evaluations);

  m.def(
      "minimize",
      [](const std::function<double(const Vector&)>& f, const Vector& x0, double sigma0,
         long max_evaluations, double target, int restarts, std::uint64_t seed) {
        MinimizeOptions o;
        o.cmaes.max_evaluations = max_evaluations;
        o.cmaes.target = target;
        o.cmaes.seed = seed;
        o.restarts = restarts;
        const auto r = minimize(f, x0, sigma0, o);
        py::dict d;
        d["x"] = r.x;
        d["value"] = r.value;
        d["evaluations"] = r.evaluations;
        d["restarts"] = r.restarts;
        d["stop"] = r.reason;
        return d;
      },
      py::arg("f"), py::arg("x0"), py::arg("sigma0"), py::arg("max_evaluations") = 0,
      py::arg("target") = -inf, py::arg("restarts") = 0, py::arg("seed") = 1,
      "Minimise f with Active-CMA-ES (IPOP restarts optional)");

  py::class_<UniformBSpline>(m, "UniformBSpline", "Non-periodic uniform cubic B-spline (6.2.3)")
      .def(py::init([](const std::vector<double>& c, double t0, double t1) {
             return UniformBSpline(c, t0, t1);
           }),
           py::arg("control"), py::arg("t0") = 0.0, py::arg("t1") = 3.141592653589793)
      .def("__call__", &UniformBSpline::operator(), py::arg("t"))
      .def("derivative", &UniformBSpline::derivative, py::arg("t"))
      .def_property_readonly("knots", &UniformBSpline::knots);

  m.def(
      "toy_episode",
      [](const std::vector<double>& control, double c_contact, double sigma_delay,
         std::uint64_t seed) {
        ToyProblem p;
        p.c_contact = c_contact;
        p.sigma_delay = sigma_delay;
        validate(p);
        std::mt19937_64 rng(seed);
        const Episode e = toy_episode(p, control, rng);
        py::dict d;
        d["outcome"] = e.outcome == Outcome::Success        ? "success"
                       : e.outcome == Outcome::EarlyFailure ? "early_failure"
                                                            : "failure_at_release";
        d["theta_fail"] = e.theta_fail;
        d["phi_mean"] = e.phi_mean;
        d["value"] = e.value;
        return d;
      },
      py::arg("control"), py::arg("c_contact") = 0.1, py::arg("sigma_delay") = 0.0,
      py::arg("seed") = 1, "One episode of the toy problem of Figure 6.7 (eqs. 6.8-6.9)");
  m.def(
      "toy_center", [](double theta) { return toy_center(ToyGeometry{}, theta); }, py::arg("theta"),
      "Centre of the success tube of the default toy geometry");

  m.def(
      "policy_study",
      [](int sessions, int threads, const std::filesystem::path& out,
         const std::vector<std::string>& panels, bool resume) {
        std::vector<StudyVariant> variants;
        for (const auto& v : figure_6_8_variants())
          if (panels.empty() || std::find(panels.begin(), panels.end(), v.panel) != panels.end())
            variants.push_back(v);
        require(!variants.empty(), "policy_study: no panel among the given ones (a-f)");
        task::PolicyStudyOptions o;
        o.sessions = sessions;
        o.run.threads = threads;
        o.run.dir = out;
        o.run.resume = resume;
        if (!out.empty()) std::filesystem::create_directories(out);
        std::vector<VariantResult> results;
        {
          py::gil_scoped_release release;
          results = task::run_policy_study(variants, ToyGeometry{}, o);
        }
        py::list l;
        for (const auto& r : results) l.append(variant_result(r));
        py::list f;
        if (panels.empty()) {
          for (const auto& x : check_findings(results)) {
            py::dict d;
            d["panel"] = x.panel;
            d["claim"] = x.claim;
            d["measured"] = x.measured;
            d["verdict"] = to_string(x.verdict);
            d["holds"] = x.holds();
            f.append(d);
          }
        }
        py::dict d;
        d["variants"] = l;
        d["findings"] = f;
        return d;
      },
      py::arg("sessions") = 1000, py::arg("threads") = 2, py::arg("out") = std::filesystem::path(),
      py::arg("panels") = std::vector<std::string>{}, py::arg("resume") = false,
      "The Figure 6.8 study; with `out` its sessions are kept there (settings.json, "
      "trials.jsonl) and resume=True keeps those of an earlier run of the same study; findings "
      "only for all panels");

  py::class_<head::Ellipsoid>(m, "Ellipsoid",
                              "Head ellipsoid (thesis 6.2.1): centre, axes u v w, a b c")
      .def(py::init([](const Eigen::Vector3d& center, const Eigen::Matrix3d& axes, double a,
                       double b, double c) {
             head::Ellipsoid e{center, axes, a, b, c};
             head::validate(e);
             return e;
           }),
           py::arg("center") = Eigen::Vector3d::Zero(),
           py::arg("axes") = Eigen::Matrix3d::Identity(), py::arg("a") = 0.08, py::arg("b") = 0.1,
           py::arg("c") = 0.1)
      .def_readonly("center", &head::Ellipsoid::center)
      .def_readonly("axes", &head::Ellipsoid::axes)
      .def_readonly("a", &head::Ellipsoid::a)
      .def_readonly("b", &head::Ellipsoid::b)
      .def_readonly("c", &head::Ellipsoid::c);
  m.def(
      "hand_frames",
      [](const head::Ellipsoid& e, double theta, double phi, double delta, bool limits) {
        const auto [l, r] =
            head::hand_frames(e, theta, phi, delta, limits ? head::default_frame_limit() : nullptr);
        auto frame = [](const head::HandFrame& f) {
          py::dict d;
          d["position"] = f.position;
          d["o"] = f.o;
          d["p"] = f.p;
          d["n"] = f.n;
          return d;
        };
        return py::make_tuple(frame(l), frame(r));
      },
      py::arg("ellipsoid"), py::arg("theta"), py::arg("phi"), py::arg("delta") = 0.01,
      py::arg("limits") = true, "Left and right hand frames, eqs. 6.5-6.7 (+ default limits)");
  m.def(
      "head_policy_path",
      [](const head::Ellipsoid& e, const std::vector<double>& control, int samples) {
        const auto p = head::head_policy_path(e, control, samples);
        Eigen::MatrixXd left(samples, 3), right(samples, 3);
        for (int i = 0; i < samples; ++i) {
          left.row(i) = p.left[i].position.transpose();
          right.row(i) = p.right[i].position.transpose();
        }
        py::dict d;
        d["theta"] = p.theta;
        d["phi"] = p.phi;
        d["left"] = left;
        d["right"] = right;
        return d;
      },
      py::arg("ellipsoid"), py::arg("control"), py::arg("samples") = 91,
      "Hand positions along a B-spline policy from the back to the front pole");
}
