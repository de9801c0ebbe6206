#include "hemline/sim/cloth.hpp"

#include <cmath>
#include <numbers>

#include "hemline/core/error.hpp"
#include "hemline/sim/mesh_topology.hpp"

namespace hemline::sim {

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
    const double kb =
        material.bend_stiffness * 3 * L * L / (tri_area[e.triangles[0]] + tri_area[e.triangles[1]]);
    h.compliance = rigid_bend ? 0.0 : 1 / kb;
    hinges_.push_back(h);
  }
}

int Cloth::add_collider(const Shape& shape) {
  validate(shape);
  colliders_.push_back(shape);
  return static_cast<int>(colliders_.size()) - 1;
}

void Cloth::set_collider(int index, const Shape& shape) {
  require(index >= 0 && index < static_cast<int>(colliders_.size()), "Cloth::set_collider: index ",
          index, " outside [0, ", colliders_.size(), ")");
  validate(shape);
  colliders_[index] = shape;
}

void Cloth::set_pinned(int i, bool pinned) {
  require(i >= 0 && i < static_cast<int>(x_.size()), "Cloth::set_pinned: particle ", i,
          " outside [0, ", x_.size(), ")");
  w_[i] = pinned ? 0.0 : w_free_[i];
  if (pinned) v_[i].setZero();
}

void Cloth::set_position(int i, const Vector3d& x) {
  require(i >= 0 && i < static_cast<int>(x_.size()), "Cloth::set_position: particle ", i,
          " outside [0, ", x_.size(), ")");
  require(x.allFinite(), "Cloth::set_position: position is not finite");
  require(w_[i] == 0, "Cloth::set_position: particle ", i, " is not pinned");
  x_[i] = x;
}

// Pushes particles out of the colliders to the contact margin; with friction, the tangential part
// of this substep's displacement is cancelled (static: |Δt| < μ_s · depth) or reduced by
// μ_k · depth (kinetic) — position-level Coulomb friction.
void Cloth::project_contacts(bool friction, StepReport& report) {
  const std::size_t n = x_.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (w_[i] == 0) continue;
    for (const auto& shape : colliders_) {
      if (const auto* el = std::get_if<EllipsoidShape>(&shape)) {  // cheap rejection
        if ((x_[i] - el->center).norm() - el->radii.maxCoeff() > mat_.thickness) continue;
      }
      const SurfacePoint sp = closest_surface_point(shape, x_[i]);
      if (sp.distance >= mat_.thickness) continue;
      if (friction) ++report.contacts;
      const double depth = mat_.thickness - sp.distance;
      x_[i] += depth * sp.normal;
      if (!friction) continue;
      const Vector3d step = x_[i] - prev_[i];
      const Vector3d tangential = step - step.dot(sp.normal) * sp.normal;
      const double t = tangential.norm();
      if (t < mat_.friction_static * depth) {
        x_[i] -= tangential;
      } else if (t > 0) {
        x_[i] -= tangential * std::min(1.0, mat_.friction_kinetic * depth / t);
      }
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
  project_contacts(true, report);
  const double h2 = h * h;
  for (const auto& e : edges_) {
    const double wsum = w_[e.a] + w_[e.b];
    if (wsum == 0) continue;
    const Vector3d d = x_[e.a] - x_[e.b];
    const double len = d.norm();
    if (len == 0) continue;
    const double C = len - e.rest;
    const double dl = -C / (wsum + e.compliance / h2);
    const Vector3d g = d / len;
    x_[e.a] += w_[e.a] * dl * g;
    x_[e.b] -= w_[e.b] * dl * g;
  }
  Vector3d grad[4];
  for (const auto& hg : hinges_) {
    const double theta = dihedral(x_[hg.v[0]], x_[hg.v[1]], x_[hg.v[2]], x_[hg.v[3]], grad);
    const double C = std::remainder(theta - hg.rest, 2 * std::numbers::pi);
    double den = hg.compliance / h2;
    for (int k = 0; k < 4; ++k) den += w_[hg.v[k]] * grad[k].squaredNorm();
    if (den <= 0) continue;
    const double dl = -C / den;
    for (int k = 0; k < 4; ++k) x_[hg.v[k]] += w_[hg.v[k]] * dl * grad[k];
  }
  const double limit = 1 + mat_.max_strain;
  for (const auto& e : edges_) {
    const double wsum = w_[e.a] + w_[e.b];
    if (wsum == 0) continue;
    const Vector3d d = x_[e.a] - x_[e.b];
    const double len = d.norm();
    if (len <= limit * e.rest) continue;
    const double dl = -(len - limit * e.rest) / wsum;
    x_[e.a] += w_[e.a] * dl * d / len;
    x_[e.b] -= w_[e.b] * dl * d / len;
  }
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
  for (int s = 0; s < opt_.substeps; ++s) substep(h, r);
  for (std::size_t i = 0; i < x_.size() && r.finite; ++i)
    r.finite = x_[i].allFinite() && v_[i].allFinite();
  if (!r.finite) {
    x_ = x0;
    v_ = v0;
  }
  r.max_strain = max_strain();
  return r;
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
