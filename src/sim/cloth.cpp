#include "hemline/sim/cloth.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>

#include <cmath>
#include <numbers>

#include "hemline/core/error.hpp"
#include "hemline/sim/constraint_order.hpp"
#include "hemline/sim/mesh_topology.hpp"

namespace hemline::sim {
namespace {
// Window of overlapped_order for the stretch and bending loops, the fastest in bench/sim_bench
// (docs/sim.md, "what was tried").
constexpr int kOverlap = 4;

// items in overlapped_order of the particles each touches.
template <class T, class Parts>
void reorder(std::vector<T>& items, std::size_t n_particles, Parts parts_of) {
  std::vector<ConstraintParticles> parts;
  parts.reserve(items.size());
  for (const T& item : items) parts.push_back(parts_of(item));
  std::vector<T> in_order;
  in_order.reserve(items.size());
  for (const int k : overlapped_order(static_cast<int>(n_particles), parts, kOverlap))
    in_order.push_back(items[k]);
  items = std::move(in_order);
}
}  // namespace

using Eigen::Vector3d;

ClothMaterial knit_material() {
  return ClothMaterial{};
}

ClothMaterial woven_material() {
  ClothMaterial m;
  m.density = 0.15;
  m.stretch_stiffness = 3000;
  m.bend_stiffness = 1e-4;
  m.max_strain = 0.05;
  m.friction_static = 0.5;
  m.friction_kinetic = 0.4;
  return m;
}

void validate(const ClothMaterial& m) {
  require(std::isfinite(m.density) && m.density > 0, "ClothMaterial: density = ", m.density,
          " kg/m^2 must be > 0");
  require(!std::isnan(m.stretch_stiffness) && m.stretch_stiffness > 0,
          "ClothMaterial: stretch_stiffness = ", m.stretch_stiffness,
          " N/m must be > 0 (compliance 1/k must be >= 0)");
  require(!std::isnan(m.bend_stiffness) && m.bend_stiffness > 0,
          "ClothMaterial: bend_stiffness = ", m.bend_stiffness,
          " N m must be > 0 (compliance 1/k must be >= 0)");
  require(std::isfinite(m.max_strain) && m.max_strain > 0,
          "ClothMaterial: max_strain = ", m.max_strain, " must be > 0");
  require(std::isfinite(m.damping) && m.damping >= 0, "ClothMaterial: damping = ", m.damping,
          " 1/s must be >= 0");
  require(std::isfinite(m.friction_static) && m.friction_static >= 0 &&
              std::isfinite(m.friction_kinetic) && m.friction_kinetic >= 0 &&
              m.friction_kinetic <= m.friction_static,
          "ClothMaterial: friction mu_s = ", m.friction_static, ", mu_k = ", m.friction_kinetic,
          " must satisfy 0 <= mu_k <= mu_s");
  require(std::isfinite(m.thickness) && m.thickness >= 0,
          "ClothMaterial: thickness = ", m.thickness, " must be >= 0");
}

double self_collision_distance_for(const TriangleMesh& mesh) {
  mesh.validate("self_collision_distance_for");
  double r = 0;
  for (const auto& t : mesh.triangles) {
    const Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const double area2 = (b - a).cross(c - a).norm();  // twice the area
    if (area2 == 0) continue;
    r = std::max(r, (b - a).norm() * (c - b).norm() * (a - c).norm() / (2 * area2));
  }
  return 1.05 * r;
}

double Cloth::dihedral(const Vector3d& x0, const Vector3d& x1, const Vector3d& x2,
                       const Vector3d& x3, Vector3d grad[4]) {
  // Bridson, Marino & Fedkiw 2003: opposite vertices x0, x1; shared edge x2 → x3.
  const Vector3d e = x3 - x2;
  const Vector3d n1 = (x0 - x2).cross(x0 - x3), n2 = (x1 - x3).cross(x1 - x2);
  const double el = e.norm(), n1s = n1.squaredNorm(), n2s = n2.squaredNorm();
  if (el == 0 || n1s == 0 || n2s == 0) {
    if (grad)
      for (int i = 0; i < 4; ++i) grad[i].setZero();
    return 0;
  }
  const Vector3d a = n1 / std::sqrt(n1s), b = n2 / std::sqrt(n2s);
  const double theta = std::atan2(a.cross(b).dot(e / el), a.dot(b));
  if (grad) {
    grad[0] = -el * n1 / n1s;
    grad[1] = -el * n2 / n2s;
    grad[2] = -((x0 - x3).dot(e) / el * n1 / n1s + (x1 - x3).dot(e) / el * n2 / n2s);
    grad[3] = (x0 - x2).dot(e) / el * n1 / n1s + (x1 - x2).dot(e) / el * n2 / n2s;
  }
  return theta;
}

Cloth::Cloth(const TriangleMesh& mesh, const ClothMaterial& material, const ClothOptions& options)
    : rest_(mesh), mat_(material), opt_(options) {
  validate(material);
  require(options.substeps >= 1, "Cloth: substeps = ", options.substeps, " must be >= 1");
  require(options.gravity.allFinite(), "Cloth: gravity is not finite");
  require(options.self_collision_interval >= 1,
          "Cloth: self_collision_interval = ", options.self_collision_interval, " must be >= 1");
  require(std::isfinite(options.self_collision_distance) && options.self_collision_distance >= 0,
          "Cloth: self_collision_distance = ", options.self_collision_distance,
          " must be finite and >= 0");
  const auto edges = mesh_edges(mesh);  // validates, rejects non-manifold / degenerate meshes
  const std::size_t n = mesh.vertices.size();
  x_ = mesh.vertices;
  v_.assign(n, Vector3d::Zero());
  mass_.assign(n, 0.0);
  std::vector<double> tri_area(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& f = mesh.triangles[t];
    tri_area[t] = 0.5 * (x_[f[1]] - x_[f[0]]).cross(x_[f[2]] - x_[f[0]]).norm();
    for (int k = 0; k < 3; ++k) mass_[f[k]] += material.density * tri_area[t] / 3;
  }
  w_.resize(n);
  for (std::size_t i = 0; i < n; ++i) w_[i] = mass_[i] > 0 ? 1 / mass_[i] : 0.0;
  w_free_ = w_;
  grasped_by_.assign(n, -1);
  const bool rigid_stretch = std::isinf(material.stretch_stiffness);
  const bool rigid_bend = std::isinf(material.bend_stiffness);
  for (const auto& e : edges) {
    const double L = (x_[e.a] - x_[e.b]).norm();
    // Spring constant of the edge from the membrane stiffness: k = Y A / L² with A the area of its
    // triangles (a regular grid then stretches like a membrane of stiffness Y along its axes).
    const double area =
        tri_area[e.triangles[0]] + (e.triangles[1] >= 0 ? tri_area[e.triangles[1]] : 0);
    const double k = material.stretch_stiffness * area / (L * L);
    edges_.push_back({e.a, e.b, L, rigid_stretch ? 0.0 : 1 / k});
    if (e.triangles[1] < 0) continue;
    auto opposite = [&](int t) {
      for (int k2 = 0; k2 < 3; ++k2) {
        const int v = mesh.triangles[t][k2];
        if (v != e.a && v != e.b) return v;
      }
      return -1;
    };
    Hinge h{};
    // Orient the edge as it runs in the first triangle.
    const auto& f0 = mesh.triangles[e.triangles[0]];
    int ea = e.a, eb = e.b;
    for (int k2 = 0; k2 < 3; ++k2)
      if (f0[k2] == e.b && f0[(k2 + 1) % 3] == e.a) std::swap(ea, eb);
    h.v[0] = opposite(e.triangles[0]);
    h.v[1] = opposite(e.triangles[1]);
    h.v[2] = ea;
    h.v[3] = eb;
    h.rest = dihedral(x_[h.v[0]], x_[h.v[1]], x_[h.v[2]], x_[h.v[3]], nullptr);
    const double area2 = tri_area[e.triangles[0]] + tri_area[e.triangles[1]];
    h.flat = std::abs(h.rest) < std::numbers::pi / 2;
    if (h.flat) {
      // Bergou et al.: edge x0 = a, x1 = b, opposite x2 = v0, x3 = v1; c0j = cot(e0, ej).
      const Vector3d &a = x_[h.v[2]], &b = x_[h.v[3]], &o0 = x_[h.v[0]], &o1 = x_[h.v[1]];
      auto cot = [](const Vector3d& u, const Vector3d& w) {
        return u.dot(w) / std::max(u.cross(w).norm(), 1e-300);
      };
      const Vector3d e0 = b - a;
      const double c01 = cot(e0, o0 - a), c02 = cot(e0, o1 - a), c03 = cot(-e0, o0 - b),
                   c04 = cot(-e0, o1 - b);
      h.K[0] = -c01 - c03;
      h.K[1] = -c02 - c04;
      h.K[2] = c03 + c04;
      h.K[3] = c01 + c02;
      // E = ½ B (3 / (A₁ + A₂)) |Σ K_i x_i|²  →  compliance (A₁ + A₂) / (3 B).
      h.compliance = rigid_bend ? 0.0 : area2 / (3 * material.bend_stiffness);
    } else {
      const double kb = material.bend_stiffness * 3 * L * L / area2;
      h.compliance = rigid_bend ? 0.0 : 1 / kb;
    }
    hinges_.push_back(h);
  }
  // The solver's order: the same projections as in mesh order, overlapped (constraint_order.hpp).
  reorder(edges_, n, [](const Edge& e) { return ConstraintParticles{e.a, e.b, -1, -1}; });
  reorder(hinges_, n, [](const Hinge& h) {
    return ConstraintParticles{h.v[0], h.v[1], h.v[2], h.v[3]};
  });
}

int Cloth::add_collider(const Shape& shape) {
  validate(shape);
  colliders_.push_back(shape);
  collider_bounds_.push_back(bounding_sphere(shape));
  collider_motion_.push_back(Eigen::Isometry3d::Identity());
  collider_moving_.push_back(0);
  return static_cast<int>(colliders_.size()) - 1;
}

void Cloth::set_collider(int index, const Shape& shape) {
  require(index >= 0 && index < static_cast<int>(colliders_.size()), "Cloth::set_collider: index ",
          index, " outside [0, ", colliders_.size(), ")");
  validate(shape);
  colliders_[index] = shape;
  collider_bounds_[index] = bounding_sphere(shape);
  collider_motion_[index] = Eigen::Isometry3d::Identity();
  collider_moving_[index] = 0;
}

void Cloth::move_collider(int index, const Eigen::Isometry3d& T) {
  require(index >= 0 && index < static_cast<int>(colliders_.size()), "Cloth::move_collider: index ",
          index, " outside [0, ", colliders_.size(), ")");
  colliders_[index] = transformed(colliders_[index], T);
  collider_bounds_[index] = bounding_sphere(colliders_[index]);
  collider_motion_[index] = T * collider_motion_[index];
  collider_moving_[index] = 1;
}

void Cloth::set_pinned(int i, bool pinned) {
  require(i >= 0 && i < static_cast<int>(x_.size()), "Cloth::set_pinned: particle ", i,
          " outside [0, ", x_.size(), ")");
  w_[i] = pinned ? 0.0 : w_free_[i];
  if (pinned) v_[i].setZero();
}

void Cloth::set_gravity(const Vector3d& g) {
  require(g.allFinite(), "Cloth::set_gravity: gravity is not finite");
  opt_.gravity = g;
}

void Cloth::set_position(int i, const Vector3d& x) {
  require(i >= 0 && i < static_cast<int>(x_.size()), "Cloth::set_position: particle ", i,
          " outside [0, ", x_.size(), ")");
  require(x.allFinite(), "Cloth::set_position: position is not finite");
  require(w_[i] == 0, "Cloth::set_position: particle ", i, " is not pinned");
  x_[i] = x;
}

// Pushes particles out of the colliders to the contact margin. The first pass of a substep
// (`first`) records each particle's deepest penetration and its normal; the last pass pushes out
// again and applies position-level Coulomb friction to the substep's whole displacement (gravity
// and cloth tension alike): the tangential part is cancelled if shorter than μ_s · depth (static),
// else shortened by μ_k · depth (kinetic), with the depth of the first pass (the penetration the
// free motion of this substep produced).
void Cloth::project_contacts(bool first, StepReport& report) {
  const std::size_t n = x_.size();
  if (first) {
    contact_depth_.assign(n, 0.0);
    contact_normal_.resize(n);
    contact_collider_.assign(n, -1);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (w_[i] == 0) continue;
    for (std::size_t c = 0; c < colliders_.size(); ++c) {
      const BoundingSphere& b = collider_bounds_[c];  // cheap rejection, no square root
      const double reach = b.radius + mat_.thickness;
      if (reach < std::numeric_limits<double>::infinity() &&
          (x_[i] - b.center).squaredNorm() > reach * reach)
        continue;
      const SurfacePoint sp = closest_surface_point(colliders_[c], x_[i]);
      if (sp.distance >= mat_.thickness) continue;
      const double depth = mat_.thickness - sp.distance;
      x_[i] += depth * sp.normal;
      if (depth > contact_depth_[i]) {
        contact_depth_[i] = depth;
        contact_normal_[i] = sp.normal;
        contact_collider_[i] = static_cast<int>(c);
      }
    }
    if (first || contact_depth_[i] == 0) continue;
    ++report.contacts;
    const Vector3d& nrm = contact_normal_[i];
    Vector3d step = x_[i] - prev_[i];
    // Relative to a moving collider's surface (its motion of this step, per substep).
    if (const int c = contact_collider_[i]; c >= 0 && collider_moving_[c])
      step -= (collider_motion_[c] * x_[i] - x_[i]) / opt_.substeps;
    const Vector3d tangential = step - step.dot(nrm) * nrm;
    const double t = tangential.norm();
    if (t < mat_.friction_static * contact_depth_[i]) {
      x_[i] -= tangential;
    } else if (t > 0) {
      x_[i] -= tangential * std::min(1.0, mat_.friction_kinetic * contact_depth_[i] / t);
    }
  }
}

void Cloth::substep(double h, StepReport& report) {
  const std::size_t n = x_.size();
  prev_ = x_;
  for (std::size_t i = 0; i < n; ++i) {
    if (w_[i] == 0) continue;
    v_[i] += h * opt_.gravity;
    x_[i] += h * v_[i];
  }
  // Grasped particles are kinematic: they sit at their place in the pinch frame; the constraint
  // forces the cloth exerts on them (plus their weight) are what the grasp must hold.
  for (auto& g : grasps_) {
    if (!g.status.active) continue;
    for (std::size_t k = 0; k < g.particles.size(); ++k) {
      const int i = g.particles[k];
      x_[i] = g.pinch * g.local[k];
      g.force_sum -= mass_[i] * opt_.gravity;
    }
  }
  project_contacts(true, report);
  const double h2 = h * h;
  // Force of a constraint on particle i (dl · ∇ᵢC / h²), collected per particle if i is grasped
  // (per particle, the constraints come in the same sequence in any order the solver may use).
  auto collect = [&](int i, const Vector3d& f) {
    if (grasped_by_[i] >= 0) held_force_[i] -= f / h2;
  };
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const Edge& e = edges_[k];
    if (edge_inv_den_[k] == 0 || w_[e.a] + w_[e.b] == 0) continue;
    const Vector3d d = x_[e.a] - x_[e.b];
    const double len = d.norm();
    if (len == 0) continue;
    const double C = len - e.rest;
    const double dl = -C * edge_inv_den_[k];
    const Vector3d g = d * (1 / len);
    x_[e.a] += w_[e.a] * dl * g;
    x_[e.b] -= w_[e.b] * dl * g;
    if (!grasps_.empty()) {
      collect(e.a, dl * g);
      collect(e.b, -dl * g);
    }
  }
  Vector3d grad[4];
  for (std::size_t hk = 0; hk < hinges_.size(); ++hk) {
    const Hinge& hg = hinges_[hk];
    if (hg.flat) {
      if (hinge_inv_den_[hk] == 0) continue;
      const Vector3d C = hg.K[0] * x_[hg.v[0]] + hg.K[1] * x_[hg.v[1]] + hg.K[2] * x_[hg.v[2]] +
                         hg.K[3] * x_[hg.v[3]];
      const Vector3d dl = -C * hinge_inv_den_[hk];
      for (int k = 0; k < 4; ++k) x_[hg.v[k]] += (w_[hg.v[k]] * hg.K[k]) * dl;
      if (!grasps_.empty())
        for (int k = 0; k < 4; ++k) collect(hg.v[k], hg.K[k] * dl);
      continue;
    }
    const double theta = dihedral(x_[hg.v[0]], x_[hg.v[1]], x_[hg.v[2]], x_[hg.v[3]], grad);
    double C = theta - hg.rest;  // both in (−π, π]: wrap once
    if (C > std::numbers::pi) C -= 2 * std::numbers::pi;
    if (C < -std::numbers::pi) C += 2 * std::numbers::pi;
    double den = hg.compliance / h2;
    for (int k = 0; k < 4; ++k) den += w_[hg.v[k]] * grad[k].squaredNorm();
    if (den <= 0) continue;
    const double dl = -C / den;
    for (int k = 0; k < 4; ++k) x_[hg.v[k]] += w_[hg.v[k]] * dl * grad[k];
    if (!grasps_.empty())
      for (int k = 0; k < 4; ++k) collect(hg.v[k], dl * grad[k]);
  }
  const double limit = 1 + mat_.max_strain;
  for (const auto& e : edges_) {
    const double wsum = w_[e.a] + w_[e.b];
    if (wsum == 0) continue;
    const Vector3d d = x_[e.a] - x_[e.b];
    const double cap = limit * e.rest;
    if (d.squaredNorm() <= cap * cap) continue;  // most edges: no square root
    const double len = d.norm();
    const double dl = -(len - cap) / wsum;
    x_[e.a] += w_[e.a] * dl * d / len;
    x_[e.b] -= w_[e.b] * dl * d / len;
    if (!grasps_.empty()) {
      collect(e.a, dl * d / len);
      collect(e.b, -dl * d / len);
    }
  }
  // Self-collision every `self_collision_interval` substeps and in the last one.
  if (opt_.self_collision_distance > 0 &&
      ((substep_index_ + 1) % opt_.self_collision_interval == 0 || last_substep_))
    self_collide();
  project_contacts(false, report);
  const double keep = std::max(0.0, 1 - mat_.damping * h);
  for (std::size_t i = 0; i < n; ++i) {
    if (w_[i] == 0) continue;
    v_[i] = (x_[i] - prev_[i]) / h * keep;
  }
}

StepReport Cloth::step(double dt) {
  require(std::isfinite(dt) && dt > 0, "Cloth::step: dt = ", dt, " must be finite and > 0");
  const auto x0 = x_, v0 = v_;
  StepReport r;
  const double h = dt / opt_.substeps;
  for (auto& g : grasps_) g.force_sum.setZero();
  held_force_.assign(x_.size(), Vector3d::Zero());
  // The XPBD denominators are constant within a step (masses and pins change only between
  // steps): 1 / (Σ w |∇C|² + α / h²) for the edges and the flat hinges, once per step.
  const double h2 = h * h;
  edge_inv_den_.resize(edges_.size());
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const Edge& e = edges_[k];
    const double den = w_[e.a] + w_[e.b] + e.compliance / h2;
    edge_inv_den_[k] = den > 0 ? 1 / den : 0.0;
  }
  hinge_inv_den_.resize(hinges_.size());
  for (std::size_t k = 0; k < hinges_.size(); ++k) {
    const Hinge& hg = hinges_[k];
    double den = hg.compliance / h2;
    for (int j = 0; j < 4; ++j) den += w_[hg.v[j]] * hg.K[j] * hg.K[j];
    hinge_inv_den_[k] = hg.flat && den > 0 ? 1 / den : 0.0;
  }
  for (int s = 0; s < opt_.substeps; ++s) {
    substep_index_ = s;
    last_substep_ = s + 1 == opt_.substeps;
    substep(h, r);
  }
  // Holding force of each grasp: the mean over the substeps of the forces it had to balance.
  for (std::size_t id = 0; id < grasps_.size(); ++id) {
    Grasp& g = grasps_[id];
    if (!g.status.active) continue;
    for (const int i : g.particles) g.force_sum += held_force_[i];
    g.status.force = g.force_sum.norm() / opt_.substeps;
    if (g.status.force > g.max_force) {
      g.status.slipped = true;
      release(static_cast<int>(id));
    }
  }
  for (auto& m : collider_motion_) m.setIdentity();  // a motion applies to one step
  collider_moving_.assign(colliders_.size(), 0);
  for (std::size_t i = 0; i < x_.size() && r.finite; ++i)
    r.finite = x_[i].allFinite() && v_[i].allFinite();
  if (!r.finite) {
    x_ = x0;
    v_ = v0;
  }
  r.max_strain = max_strain();
  return r;
}

double pinch_distance(const Eigen::Isometry3d& pinch, double span, const Eigen::Vector3d& x) {
  const Vector3d d = x - pinch.translation();
  const Vector3d axis = -pinch.linear().col(2).normalized();
  const double t = std::clamp(d.dot(axis), 0.0, span);
  return (d - t * axis).norm();
}

namespace {
void check_pinch(const char* who, const Eigen::Isometry3d& pinch, double reach, double max_force,
                 double span) {
  require(std::isfinite(reach) && reach > 0, who, ": reach = ", reach, " must be > 0");
  require(std::isfinite(max_force) && max_force > 0, who, ": max_force = ", max_force,
          " must be > 0");
  require(std::isfinite(span) && span >= 0, who, ": span = ", span, " must be >= 0");
  require(pinch.matrix().allFinite(), who, ": the pinch pose is not finite");
}
}  // namespace

int Cloth::grasp(const Eigen::Isometry3d& pinch, double reach, double max_force, double span) {
  check_pinch("Cloth::grasp", pinch, reach, max_force, span);
  return attach(pinch, max_force,
                [&](std::size_t i) { return pinch_distance(pinch, span, x_[i]) <= reach; });
}

int Cloth::grasp_touched_layer(const Eigen::Isometry3d& pinch, double reach, double max_force,
                               double span) {
  check_pinch("Cloth::grasp_touched_layer", pinch, reach, max_force, span);
  const std::size_t n = x_.size();
  std::vector<double> dist(n);
  for (std::size_t i = 0; i < n; ++i) dist[i] = pinch_distance(pinch, span, x_[i]);
  auto free_in_reach = [&](std::size_t i) {
    return w_[i] != 0 && grasped_by_[i] < 0 && dist[i] <= reach;
  };
  int nearest = -1;
  for (std::size_t i = 0; i < n; ++i)
    if (free_in_reach(i) && (nearest < 0 || dist[i] < dist[static_cast<std::size_t>(nearest)]))
      nearest = static_cast<int>(i);
  if (nearest < 0) return -1;
  // Breadth-first through the edges between particles inside the region.
  std::vector<std::vector<int>> adj(n);
  for (const Edge& e : edges_)
    if (free_in_reach(static_cast<std::size_t>(e.a)) &&
        free_in_reach(static_cast<std::size_t>(e.b))) {
      adj[static_cast<std::size_t>(e.a)].push_back(e.b);
      adj[static_cast<std::size_t>(e.b)].push_back(e.a);
    }
  std::vector<char> layer(n, 0);
  std::vector<int> queue{nearest};
  layer[static_cast<std::size_t>(nearest)] = 1;
  for (std::size_t k = 0; k < queue.size(); ++k)
    for (int j : adj[static_cast<std::size_t>(queue[k])])
      if (!layer[static_cast<std::size_t>(j)])
        layer[static_cast<std::size_t>(j)] = 1, queue.push_back(j);
  return attach(pinch, max_force, [&](std::size_t i) { return layer[i] != 0; });
}

int Cloth::attach(const Eigen::Isometry3d& pinch, double max_force,
                  const std::function<bool(std::size_t)>& held) {
  Grasp g;
  g.pinch = pinch;
  g.max_force = max_force;
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (w_[i] == 0 || grasped_by_[i] >= 0 || !held(i)) continue;
    g.particles.push_back(static_cast<int>(i));
    g.local.push_back(pinch.inverse() * x_[i]);
  }
  if (g.particles.empty()) return -1;
  const int id = static_cast<int>(grasps_.size());
  for (const int i : g.particles) {
    grasped_by_[i] = id;
    w_[i] = 0;  // kinematic while held
  }
  g.status.active = true;
  g.status.particles = static_cast<int>(g.particles.size());
  grasps_.push_back(std::move(g));
  return id;
}

namespace {
// Closest points of segments p0–p1 and q0–q1 (Ericson, Real-Time Collision Detection 5.1.9).
void closest_points(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0, const Vector3d& q1,
                    Vector3d& cp, Vector3d& cq) {
  const Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-18 && e <= 1e-18) {
    s = t = 0;
  } else if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), den = a * e - b * b;
      s = den > 1e-18 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  cp = p0 + s * d1;
  cq = q0 + t * d2;
}
}  // namespace

int Cloth::grasp_between(const CapsuleShape& thumb, const CapsuleShape& finger,
                         const Eigen::Isometry3d& pinch, double max_gap, double max_force) {
  validate(Shape{thumb});
  validate(Shape{finger});
  require(std::isfinite(max_gap) && max_gap >= 0, "Cloth::grasp_between: max_gap = ", max_gap,
          " must be >= 0");
  require(std::isfinite(max_force) && max_force > 0,
          "Cloth::grasp_between: max_force = ", max_force, " must be > 0");
  require(pinch.matrix().allFinite(), "Cloth::grasp_between: the pinch pose is not finite");
  Vector3d ct, cf;
  closest_points(thumb.a, thumb.b, finger.a, finger.b, ct, cf);
  const double gap = (ct - cf).norm() - thumb.radius - finger.radius;
  if (gap > max_gap) return -1;  // the hand is not closed
  // Between the fingers: touching both, i.e. within the gap (plus the cloth's thickness) of
  // each finger's surface.
  const double w = std::max(gap, 0.0) + mat_.thickness;
  const Shape t{thumb}, f{finger};
  return attach(pinch, max_force, [&](std::size_t i) {
    return closest_surface_point(t, x_[i]).distance <= w &&
           closest_surface_point(f, x_[i]).distance <= w;
  });
}

void Cloth::check_grasp(int id) const {
  require(id >= 0 && id < static_cast<int>(grasps_.size()), "Cloth: grasp id ", id, " outside [0, ",
          grasps_.size(), ")");
}

void Cloth::move_grasp(int id, const Eigen::Isometry3d& pinch) {
  check_grasp(id);
  require(pinch.matrix().allFinite(), "Cloth::move_grasp: the pinch pose is not finite");
  grasps_[id].pinch = pinch;
}

void Cloth::release(int id) {
  check_grasp(id);
  Grasp& g = grasps_[id];
  for (const int i : g.particles) {
    grasped_by_[i] = -1;
    w_[i] = w_free_[i];
    // Leave with the pinch's velocity, not zero.
  }
  g.status.active = false;
  g.status.particles = 0;
}

GraspStatus Cloth::grasp_status(int id) const {
  check_grasp(id);
  return grasps_[id].status;
}

const std::vector<int>& Cloth::grasp_particles(int id) const {
  check_grasp(id);
  return grasps_[id].particles;
}

// All pairs (i < j) closer than `radius` now and further apart than the collision distance in
// the rest shape, by a spatial hash of cells of size `radius`: every particle within `radius` of
// x lies in one of the 8 cells that the box [x − r, x + r] overlaps (per axis: x's cell and the
// neighbour on the side of x's half); duplicate buckets (hash collisions) are visited once.
void Cloth::build_self_collision_pairs(double radius) {
  const double d = opt_.self_collision_distance, r2 = radius * radius;
  const int n = static_cast<int>(x_.size());
  int table = 1;
  while (table < 2 * n) table <<= 1;  // power of two: the hash takes high bits, no division
  int bits = 0;
  while ((1 << bits) < table) ++bits;
  auto cell_hash = [&](int cx, int cy, int cz) {
    // Pack the three cell coordinates (21 bits each) and take the high bits of a Fibonacci hash.
    const std::uint64_t key = (static_cast<std::uint64_t>(cx & 0x1fffff) << 42) |
                              (static_cast<std::uint64_t>(cy & 0x1fffff) << 21) |
                              static_cast<std::uint64_t>(cz & 0x1fffff);
    return static_cast<int>((key * 0x9E3779B97F4A7C15ULL) >> (64 - bits));
  };
  const double cell = 2 * radius;
  auto cell_coord = [&](double v) { return static_cast<int>(std::floor(v / cell)); };
  auto side = [&](double v, int c) { return v / cell - c < 0.5 ? -1 : 1; };
  // Counting sort of the particles by cell hash; a cell's entries ascend in particle index.
  cell_start_.assign(table + 1, 0);
  cell_of_.resize(n);
  cell_coord_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3i q(cell_coord(x_[i].x()), cell_coord(x_[i].y()), cell_coord(x_[i].z()));
    cell_coord_[i] = q;
    cell_of_[i] = cell_hash(q.x(), q.y(), q.z());
    ++cell_start_[cell_of_[i] + 1];
  }
  for (int c = 0; c < table; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_entries_.resize(n);
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) cell_entries_[cell_fill_[cell_of_[i]]++] = i;
  // The candidates' positions in cell order, so that a cell is read contiguously.
  cell_x_.resize(n);
  for (int k = 0; k < n; ++k) cell_x_[k] = x_[cell_entries_[k]];
  sc_pairs_.clear();
  const int* entries = cell_entries_.data();
  // Particles are taken in index order and a bucket's entries ascend, so the entries after i in a
  // bucket start where that bucket's already-taken particles end: one cursor per bucket.
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) {
    ++cell_fill_[cell_of_[i]];  // i itself is taken
    const Eigen::Vector3i& q = cell_coord_[i];
    const Vector3d xi = x_[i];
    const int sx = side(xi.x(), q.x()), sy = side(xi.y(), q.y()), sz = side(xi.z(), q.z());
    const std::size_t first_pair = sc_pairs_.size();
    int seen[8], nseen = 0;
    for (int dx = 0; dx <= 1; ++dx)
      for (int dy = 0; dy <= 1; ++dy)
        for (int dz = 0; dz <= 1; ++dz) {
          const int c = cell_hash(q.x() + dx * sx, q.y() + dy * sy, q.z() + dz * sz);
          bool dup = false;
          for (int k = 0; k < nseen; ++k) dup = dup || seen[k] == c;
          if (dup) continue;
          seen[nseen++] = c;
          // Each pair once, from its lower index: the cell's entries after i.
          const int* last = entries + cell_start_[c + 1];
          for (const int* e = entries + cell_fill_[c]; e != last; ++e) {
            if ((xi - cell_x_[e - entries]).squaredNorm() >= r2) continue;
            const int j = *e;
            // Pairs that are this close in the rest shape are neighbours, not a collision.
            if ((rest_.vertices[i] - rest_.vertices[j]).squaredNorm() < 1.0201 * d * d) continue;
            sc_pairs_.emplace_back(i, j);  // pinned pairs too: they may be released later
          }
        }
    // Pairs in (i, j) order whatever the cells were: the projections then do not depend on when
    // the list was built, only on which pairs are within reach.
    // (A merge of at most 8 ascending runs of a few pairs: insertion sort.)
    for (std::size_t a = first_pair + 1; a < sc_pairs_.size(); ++a)
      for (std::size_t b = a; b > first_pair && sc_pairs_[b].second < sc_pairs_[b - 1].second; --b)
        std::swap(sc_pairs_[b], sc_pairs_[b - 1]);
  }
  sc_x0_ = x_;
}

void Cloth::self_collide() {
  const double d = opt_.self_collision_distance, d2 = d * d;
  const double skin = d;  // measured: 0.75–2 d cost the same; d keeps the list short
  // Rebuild the pair list when two particles may have approached by more than the skin since the
  // last build: |Δxᵢ − Δxⱼ| ≤ |Δxᵢ − c| + |Δxⱼ − c| for any c (here the mean displacement, so
  // that the garment moving as a whole does not count), bounded by the two largest such terms.
  bool rebuild = sc_x0_.size() != x_.size();
  if (!rebuild) {
    Vector3d c = Vector3d::Zero();
    for (std::size_t i = 0; i < x_.size(); ++i) c += x_[i] - sc_x0_[i];
    c /= static_cast<double>(x_.size());
    double m1 = 0, m2 = 0;  // the two largest squared distances
    for (std::size_t i = 0; i < x_.size(); ++i) {
      const double q = (x_[i] - sc_x0_[i] - c).squaredNorm();
      if (q > m2) {
        m2 = std::min(q, m1);
        m1 = std::max(q, m1);
      }
    }
    rebuild = std::sqrt(m1) + std::sqrt(m2) > skin;
  }
  if (rebuild) build_self_collision_pairs(d + skin);
  for (const auto& [i, j] : sc_pairs_) {
    const Vector3d delta = x_[i] - x_[j];
    const double dist2 = delta.squaredNorm();
    if (dist2 >= d2 || dist2 == 0) continue;
    const double wsum = w_[i] + w_[j];
    if (wsum == 0) continue;  // both pinned or grasped
    const double dist = std::sqrt(dist2);
    const Vector3d corr = (d - dist) / (dist * wsum) * delta;
    x_[i] += w_[i] * corr;
    x_[j] -= w_[j] * corr;
  }
}

double Cloth::total_mass() const {
  double m = 0;
  for (const double v : mass_) m += v;
  return m;
}

double Cloth::max_strain() const {
  double s = 0;
  for (const auto& e : edges_) s = std::max(s, (x_[e.a] - x_[e.b]).norm() / e.rest - 1);
  return s;
}

double Cloth::energy() const {
  double E = 0;
  for (std::size_t i = 0; i < x_.size(); ++i)
    E += 0.5 * mass_[i] * v_[i].squaredNorm() - mass_[i] * opt_.gravity.dot(x_[i]);
  for (const auto& e : edges_) {
    if (e.compliance == 0) continue;
    const double C = (x_[e.a] - x_[e.b]).norm() - e.rest;
    E += 0.5 * C * C / e.compliance;
  }
  for (const auto& hg : hinges_) {
    if (hg.compliance == 0) continue;
    if (hg.flat) {
      const Vector3d C = hg.K[0] * x_[hg.v[0]] + hg.K[1] * x_[hg.v[1]] + hg.K[2] * x_[hg.v[2]] +
                         hg.K[3] * x_[hg.v[3]];
      E += 0.5 * C.squaredNorm() / hg.compliance;
      continue;
    }
    const double C = std::remainder(
        dihedral(x_[hg.v[0]], x_[hg.v[1]], x_[hg.v[2]], x_[hg.v[3]], nullptr) - hg.rest,
        2 * std::numbers::pi);
    E += 0.5 * C * C / hg.compliance;
  }
  return E;
}

TriangleMesh Cloth::mesh() const {
  TriangleMesh m = rest_;
  m.vertices = x_;
  m.normals.clear();
  return m;
}

}  // namespace hemline::sim
