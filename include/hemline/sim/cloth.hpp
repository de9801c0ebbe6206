// XPBD cloth (Macklin, Müller & Chentanez 2016; "small steps", Macklin et al. 2019): every step is
// split into substeps, each predicting positions under gravity, resolving contacts with rigid
// shapes (position-level Coulomb friction), then projecting once: stretch (compliant edge
// constraints from a membrane stiffness in N/m), bending (dihedral-angle constraints from a bending
// stiffness in N·m), a hard strain limit, and a last frictionless push out of the colliders.
// Velocities follow from positions; a linear damping rate (1/s) is applied per substep.
// Deterministic: the same inputs give bit-identical states on one build (fixed constraint order, no
// threads).
//
// Units: metres, seconds, kilograms; gravity default (0, 0, −9.81).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "hemline/core/mesh.hpp"
#include "hemline/sim/colliders.hpp"

namespace hemline::sim {

struct ClothMaterial {
  double density = 0.25;           ///< areal density (kg/m²)
  double stretch_stiffness = 300;  ///< membrane stiffness Y (N/m); ∞ = inextensible
  double bend_stiffness = 2e-5;    ///< bending stiffness (N·m)
  double max_strain = 0.15;        ///< hard strain limit: no edge longer than (1 + max) L₀
  double damping = 0.5;            ///< velocity damping rate (1/s)
  double friction_static = 0.6;    ///< μ_s against colliders
  double friction_kinetic = 0.5;   ///< μ_k against colliders
  double thickness = 0.003;        ///< contact margin (m)
};
/// Presets: knitted (soft, stretchy: cap, stocking) and woven (stiff: pants, sweater).
ClothMaterial knit_material();
ClothMaterial woven_material();
/// @throws InvalidArgument on NaN, negative values, compliance < 0 (stiffness ≤ 0), μ_k > μ_s.
void validate(const ClothMaterial& m);

struct ClothOptions {
  Eigen::Vector3d gravity{0, 0, -9.81};
  int substeps = 8;
  /// Self-collision: the minimum distance (m) kept between particles that are further apart than
  /// this in the rest shape (spatial hash, every `self_collision_interval` substeps and in the
  /// last); 0 = off. A particle
  /// cannot pass through a layer only if this exceeds the circumradius of the layer's triangles —
  /// see self_collision_distance_for().
  double self_collision_distance = 0;
  /// Substeps between self-collision passes: at 8 substeps of 1/1920 s, 4 substeps of cloth motion
  /// (≈ 2 mm at 1 m/s) are far below the collision distance.
  int self_collision_interval = 4;
};

/// The smallest self-collision distance that keeps particles from slipping through the triangles
/// of `mesh`: 1.05 × the largest triangle circumradius.
double self_collision_distance_for(const TriangleMesh& mesh);

/// The distance of `x` from a pinch's fingers: from the segment that runs from the pinch point
/// back along the pinch frame's −z (the approach axis, fingertips → palm) by `span` (≥ 0; 0 =
/// the pinch point). The region Cloth::grasp() takes is where this is ≤ its reach.
double pinch_distance(const Eigen::Isometry3d& pinch, double span, const Eigen::Vector3d& x);

/// A grasp: particles within `reach` of the pinch point follow the pinch frame rigidly (kinematic);
/// the holding force is the sum of the constraint forces the cloth exerts on them plus their
/// weight, averaged over a step's substeps; the grasp lets go ("slips") in a step where it exceeds
/// `max_force` (grip × friction).
struct GraspStatus {
  bool active = false;   ///< holding particles now
  bool slipped = false;  ///< let go because the force exceeded max_force
  int particles = 0;     ///< attached particles
  double force = 0;      ///< holding force in the last step (N)
};

/// What a step did, and whether the state is still finite.
struct StepReport {
  bool finite = true;  ///< false: a NaN/inf appeared; the state was restored to before the step
  double max_strain = 0;
  int contacts = 0;
};

class Cloth {
 public:
  /// @throws InvalidArgument on an invalid, non-manifold or degenerate mesh, an invalid material,
  /// or
  ///   substeps < 1.
  Cloth(const TriangleMesh& mesh, const ClothMaterial& material, const ClothOptions& options = {});

  /// Static or kinematic collision shape (index returned; update with set_collider).
  int add_collider(const Shape& shape);
  /// Replaces a collider (a teleport: friction sees it at rest).
  void set_collider(int index, const Shape& shape);
  /// Moves a kinematic collider by the rigid motion T (world frame) over the next step: the shape
  /// is placed at once, and the friction of that step acts on the cloth's motion relative to the
  /// collider's surface (T x − x spread over the substeps), so a moving support carries the cloth.
  /// @throws InvalidArgument for an index out of range, a non-rigid T or a mesh collider.
  void move_collider(int index, const Eigen::Isometry3d& T);
  /// Pins particle i at its current position (inverse mass 0), or releases it.
  void set_pinned(int i, bool pinned);
  /// Changes gravity (e.g. to tilt the scene in a firmness test).
  /// @throws InvalidArgument if not finite.
  void set_gravity(const Eigen::Vector3d& g);
  /// Moves a pinned particle (kinematic attachment).
  void set_position(int i, const Eigen::Vector3d& x);

  /// Advances the cloth by dt seconds.
  /// @throws InvalidArgument if dt ≤ 0 or not finite.
  StepReport step(double dt);

  /// Closes a grasp at `pinch` (world frame): attaches every free particle within `reach` (m)
  /// of the fingers' span — the segment from the pinch point back along the pinch frame's −z
  /// (the approach axis: from the fingertips towards the palm) by `span` m; span 0 = the pinch
  /// point alone (a ball). Returns the grasp id, or −1 if no particle is within reach (nothing
  /// is attached; a result, not an error).
  /// @throws InvalidArgument if reach ≤ 0, max_force ≤ 0 or span < 0, or any is not finite.
  int grasp(const Eigen::Isometry3d& pinch, double reach, double max_force, double span = 0);
  /// As grasp(), but only the layer the pinch touches: the free particles within reach of the
  /// span that are connected to the nearest one through cloth edges inside that region.
  /// Fingertips closing on a garment lying flat take its top layer, not the layer beneath
  /// (unless a fold joins them within reach); fingers straddling a garment's wall take the wall.
  int grasp_touched_layer(const Eigen::Isometry3d& pinch, double reach, double max_force,
                          double span = 0);
  /// A kinematic finger pair closing on the cloth (thesis 6.3.3: the cap held between thumb and
  /// forefinger): attaches every free particle between the two capsules — within the gap between
  /// their surfaces (plus the cloth thickness) of both — to the frame `pinch` (as grasp()). Returns
  /// −1 (a result, not an error) when the fingers' surfaces are more than `max_gap` apart (the hand
  /// is not closed) or nothing is between them. The capsules themselves are not colliders (add them
  /// with add_collider).
  /// @throws InvalidArgument for invalid capsules, max_gap < 0, max_force ≤ 0 or a non-finite
  /// pinch.
  int grasp_between(const CapsuleShape& thumb, const CapsuleShape& finger,
                    const Eigen::Isometry3d& pinch, double max_gap, double max_force);
  /// Moves a grasp's pinch frame (the attached particles follow in the next step).
  void move_grasp(int id, const Eigen::Isometry3d& pinch);
  /// Opens a grasp: its particles are released.
  void release(int id);
  GraspStatus grasp_status(int id) const;
  /// The particles a grasp attached (whether or not it still holds them).
  const std::vector<int>& grasp_particles(int id) const;

  const std::vector<Eigen::Vector3d>& positions() const { return x_; }
  const std::vector<Eigen::Vector3d>& velocities() const { return v_; }
  const TriangleMesh& rest_mesh() const { return rest_; }
  double mass(int i) const { return mass_[i]; }
  double total_mass() const;
  /// Largest relative edge elongation (L − L₀)/L₀.
  double max_strain() const;
  /// Kinetic + gravitational + stretch + bending energy (J), gravity potential relative to z = 0.
  double energy() const;
  /// The current mesh (rest topology, current positions).
  TriangleMesh mesh() const;

  /// Dihedral angle of hinge h and its gradient with respect to its four particles (tests).
  /// A bending hinge. `flat` hinges (rest dihedral below π/2: fabric is flat at rest) use the
  /// quadratic isometric bending model of Bergou et al. 2006 — the vector constraint Σ K_i x_i = 0
  /// with cotangent weights, linear in the positions and ~5× cheaper than a dihedral angle; hinges
  /// folded at rest (seams, |θ₀| ≥ π/2) keep the dihedral-angle constraint with their rest angle.
  struct Hinge {
    int v[4];  ///< opposite 0, opposite 1, edge a, edge b
    double rest = 0, compliance = 0;
    bool flat = false;
    double K[4] = {0, 0, 0, 0};  ///< isometric weights (flat hinges), in the order of v
  };
  const std::vector<Hinge>& hinges() const { return hinges_; }  ///< in the solver's order
  static double dihedral(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                         const Eigen::Vector3d& x2, const Eigen::Vector3d& x3,
                         Eigen::Vector3d grad[4]);

 private:
  struct Edge {
    int a, b;
    double rest, compliance;
  };
  struct Grasp {
    Eigen::Isometry3d pinch;
    std::vector<int> particles;
    std::vector<Eigen::Vector3d> local;  ///< particle positions in the pinch frame
    double max_force = 0;
    GraspStatus status;
    Eigen::Vector3d force_sum = Eigen::Vector3d::Zero();  ///< Σ over substeps of held forces
  };
  void substep(double h, StepReport& report);
  void self_collide();
  void build_self_collision_pairs(double radius);
  void check_grasp(int id) const;
  /// Attaches the free particles for which `held` is true to a new grasp; −1 if there is none.
  int attach(const Eigen::Isometry3d& pinch, double max_force,
             const std::function<bool(std::size_t)>& held);  ///< held(particle index)
  void project_contacts(bool first, StepReport& report);

  TriangleMesh rest_;
  ClothMaterial mat_;
  ClothOptions opt_;
  std::vector<Eigen::Vector3d> x_, v_, prev_;
  std::vector<double> mass_, w_, w_free_;
  std::vector<Edge> edges_;
  std::vector<Hinge> hinges_;
  std::vector<Shape> colliders_;
  std::vector<BoundingSphere> collider_bounds_;       ///< cheap rejection before the exact query
  std::vector<Eigen::Isometry3d> collider_motion_;    ///< this step's motion per collider
  std::vector<int> contact_collider_;                 ///< collider of the deepest contact
  std::vector<char> collider_moving_;                 ///< motion ≠ identity this step
  std::vector<double> edge_inv_den_, hinge_inv_den_;  ///< per step (see step())
  std::vector<Grasp> grasps_;
  std::vector<int> grasped_by_;              ///< grasp id per particle, −1 if free
  std::vector<Eigen::Vector3d> held_force_;  ///< this step's constraint forces per held particle
  // Self-collision spatial hash (reused).
  std::vector<int> cell_start_, cell_entries_, cell_of_, cell_fill_;
  std::vector<Eigen::Vector3i> cell_coord_;
  std::vector<Eigen::Vector3d> cell_x_;  // positions in cell order
  // Verlet list: the non-neighbour pairs within d + skin at the last build, in (i, j) order, and
  // the positions then; rebuilt when two particles may have approached by more than the skin
  // since (so no pair within d is missed).
  std::vector<std::pair<int, int>> sc_pairs_;
  std::vector<Eigen::Vector3d> sc_x0_;
  std::vector<double> contact_depth_;  ///< this substep's deepest penetration per particle
  std::vector<Eigen::Vector3d> contact_normal_;
  int substep_index_ = 0;
  bool last_substep_ = true;
};

}  // namespace hemline::sim
