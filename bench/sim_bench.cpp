// Cloth speed, side by side with Bullet's classic soft body (Debian libbullet-dev, benchmark only):
// the same ~2k-node knit cap (generated garment, 7.5 mm spacing) dropped onto a head (sphere of
// radius 10 cm — Bullet has no ellipsoid primitive), 1/240 s steps with 8 substeps (Bullet:
// stepSimulation(1/240, 8, 1/1920)), contact and friction on, self-collision on (Bullet: VF_SS).
// Each benchmark iteration is one step, 240 of them after 0.5 s of settling; the median of the
// repetitions is reported and the
// real-time factor is (1/240 s) / median. Both max strains are printed after the run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>

#include "hemline/sim/cloth.hpp"
#include "hemline/sim/garment.hpp"
#include "hemline/sim/mesh_topology.hpp"
#include "ratio_reporter.hpp"

#ifdef HEMLINE_BENCH_BULLET
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>
#endif

namespace {

using namespace hemline;
constexpr double kDt = 1.0 / 240;
constexpr double kHeadRadius = 0.1;

TriangleMesh cap_mesh() {
  sim::GarmentOptions o;
  o.spacing = 0.0075;
  TriangleMesh m = sim::make_garment(sim::GarmentKind::KnitCap, o).mesh;
  const Eigen::Vector3d c = m.bounds().center();
  for (auto& v : m.vertices)
    v = Eigen::Vector3d(v.x() - c.x(), v.y() - c.y(), v.z() + kHeadRadius + 0.03);
  return m;
}

double max_strain(const TriangleMesh& rest, const std::vector<Eigen::Vector3d>& x) {
  double s = 0;
  for (const auto& e : sim::mesh_edges(rest))
    s = std::max(s,
                 (x[e.a] - x[e.b]).norm() / (rest.vertices[e.a] - rest.vertices[e.b]).norm() - 1);
  return s;
}

void hemline_cap(benchmark::State& state) {
  const TriangleMesh mesh = cap_mesh();
  sim::ClothOptions o;
  o.substeps = 8;
  o.self_collision_distance = sim::self_collision_distance_for(mesh);
  sim::Cloth cloth(mesh, sim::knit_material(), o);
  cloth.add_collider(sim::SphereShape{Eigen::Vector3d::Zero(), kHeadRadius});
  for (int s = 0; s < 120; ++s) cloth.step(kDt);
  int contacts = 0;
  for (auto _ : state) contacts = cloth.step(kDt).contacts;
  state.counters["particles"] = static_cast<double>(mesh.vertices.size());
  state.counters["contacts_per_step"] = contacts;
  state.counters["max_strain"] = max_strain(mesh, cloth.positions());
}

#ifdef HEMLINE_BENCH_BULLET
void bullet_cap(benchmark::State& state) {
  const TriangleMesh mesh = cap_mesh();
  btSoftBodyRigidBodyCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btSoftRigidDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, -9.81f));
  btSoftBodyWorldInfo& info = world.getWorldInfo();
  info.m_gravity = btVector3(0, 0, -9.81f);
  info.m_sparsesdf.Initialize();
  btSphereShape head(static_cast<btScalar>(kHeadRadius));
  btDefaultMotionState motion;
  btRigidBody body(btRigidBody::btRigidBodyConstructionInfo(0, &motion, &head));
  body.setFriction(0.6f);
  world.addRigidBody(&body);
  std::vector<btScalar> v;
  for (const auto& p : mesh.vertices)
    for (int k = 0; k < 3; ++k) v.push_back(static_cast<btScalar>(p[k]));
  std::vector<int> t;
  for (const auto& f : mesh.triangles)
    for (int k = 0; k < 3; ++k) t.push_back(f[k]);
  btSoftBody* cloth = btSoftBodyHelpers::CreateFromTriMesh(info, v.data(), t.data(),
                                                           static_cast<int>(mesh.triangles.size()));
  cloth->m_materials[0]->m_kLST = 1.0f;  // the stiffest Bullet allows
  cloth->m_cfg.kDF = 0.6f;
  cloth->m_cfg.kDP = 0.005f;
  cloth->m_cfg.piterations = 4;
  cloth->m_cfg.collisions = btSoftBody::fCollision::SDF_RS | btSoftBody::fCollision::VF_SS;
  cloth->generateClusters(0);
  const sim::Cloth probe(mesh, sim::knit_material());
  cloth->setTotalMass(static_cast<btScalar>(probe.total_mass()));
  world.addSoftBody(cloth);
  for (int s = 0; s < 120; ++s)
    world.stepSimulation(static_cast<btScalar>(kDt), 8, static_cast<btScalar>(kDt / 8));
  for (auto _ : state)
    world.stepSimulation(static_cast<btScalar>(kDt), 8, static_cast<btScalar>(kDt / 8));
  std::vector<Eigen::Vector3d> x;
  for (int i = 0; i < cloth->m_nodes.size(); ++i) {
    const btVector3& p = cloth->m_nodes[i].m_x;
    x.emplace_back(p.x(), p.y(), p.z());
  }
  state.counters["particles"] = static_cast<double>(x.size());
  state.counters["max_strain"] = max_strain(mesh, x);
  world.removeSoftBody(cloth);
  delete cloth;
  world.removeRigidBody(&body);
}
#endif

}  // namespace

int main(int argc, char** argv) {
  // A fixed 1 s of simulation (240 steps) after the settling, so that every repetition times the
  // same stretch of the episode (the cost per step changes as the cap comes to rest).
  benchmark::RegisterBenchmark("cap_on_head_step/hemline", hemline_cap)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(240)
      ->Repetitions(5)
      ->ReportAggregatesOnly(true);
#ifdef HEMLINE_BENCH_BULLET
  benchmark::RegisterBenchmark("cap_on_head_step/bullet", bullet_cap)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(240)
      ->Repetitions(5)
      ->ReportAggregatesOnly(true);
#endif
  return hemline::bench::run_with_ratios(argc, argv);
}
