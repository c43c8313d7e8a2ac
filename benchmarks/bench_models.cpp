// Micro-benchmarks of robot descriptions with mesh collision geometry: the
// validity check of a two-arm cell and the cost of building its collision world,
// for each way of checking meshes (MeshCollision::Convex, one hull per mesh, and
// MeshCollision::Bvh, the meshes as given).
//
// Models (installed from PyPI; the folder holding the packages is read from the
// environment variable IKSWITCH_SITE_PACKAGES, which scripts/dev bench sets):
//   UR5    example-robot-data  robots/ur_description/urdf/ur5_robot.urdf, base_link -> tool0
//   Panda  pybullet_data       franka_panda/panda.urdf, panda_link0 -> panda_hand (fingers at 0)
// The cell is the VS060 benchmark's (bench_kinematics.cpp, BM_ValidityCheck) with
// the arms swapped: bases at (0, -0.536, 0) and (0, 0.536, 0), the object
// urdf/lshape.urdf held by the first arm 5 cm beyond its tip (its last link and
// fingers may touch it), the environment urdf/workcell.urdf; and a variant with
// pybullet_data's table/table.urdf (a mesh environment with scale) in front of the
// arms at x = 0.7.
//
//   BM_Validity/<arm>/<mode>         inCollision of random composite configurations
//                                    (uniform in the limits, first-hit exit); counters:
//                                    collision_fraction, checked_pairs.
//   BM_ValidityFree/<arm>/<mode>     the same on collision-free samples only (every pair visited).
//   BM_ValidityTable/<arm>/<mode>    the cell with the mesh table added, all samples.
//   BM_BuildWorld/<arm>/<mode>       constructing the CollisionWorld from loaded arms and
//                                    bodies: FCL geometry (hulls with Qhull, or BVHs), pairs.
//   BM_LoadArm/<arm>                 Arm construction from the URDF (mesh files are read once
//                                    per process and cached; the first, cold load is the
//                                    counter cold_load_ms).
#include <benchmark/benchmark.h>

#include <ikswitch/collision/collision_world.hpp>
#include <ikswitch/model/arm.hpp>
#include <ikswitch/model/geometry.hpp>

#include <chrono>
#include <cstdlib>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace {

using ikswitch::Arm;
using ikswitch::CollisionQuery;
using ikswitch::CollisionWorld;
using ikswitch::CollisionWorkspace;
using ikswitch::MeshCollision;
using ikswitch::Pose;
using ikswitch::RigidBody;

constexpr size_t kPool = 1000;
constexpr unsigned kSeed = 20240611;

std::string sitePackages() {
  const char* s = std::getenv("IKSWITCH_SITE_PACKAGES");
  return s ? s : "";
}
std::string urdf(const std::string& name) { return std::string(IKSWITCH_URDF_DIR) + "/" + name; }

Pose translation(double x, double y, double z) {
  Pose T = Pose::Identity();
  T.translation() << x, y, z;
  return T;
}

struct ArmModel {
  std::string path, base, tip;
  std::vector<std::string> grasp_links;
};

ArmModel armModel(const std::string& name) {
  const std::string sp = sitePackages();
  if (name == "ur5")
    return {sp + "/cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf", "base_link", "tool0",
            {"wrist_3_link"}};
  return {sp + "/pybullet_data/franka_panda/panda.urdf", "panda_link0", "panda_hand",
          {"panda_hand", "panda_leftfinger", "panda_rightfinger"}};
}

double coldLoadMs(const std::string& arm) {
  static std::map<std::string, double> cold;
  auto it = cold.find(arm);
  if (it != cold.end()) return it->second;
  const auto m = armModel(arm);
  const auto t0 = std::chrono::steady_clock::now();
  Arm a(m.path, m.base, m.tip);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return cold[arm] = ms;
}

Eigen::VectorXd randomQ(const Arm& arm, std::mt19937& rng) {
  Eigen::VectorXd q(arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    const double lo = std::isfinite(arm.lower()[i]) ? arm.lower()[i] : -M_PI;
    const double hi = std::isfinite(arm.upper()[i]) ? arm.upper()[i] : M_PI;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

struct Cell {
  struct Sample {
    std::vector<Eigen::VectorXd> q;
    Pose object;
  };
  std::vector<Arm> arms;
  RigidBody object;
  std::vector<std::pair<RigidBody, Pose>> env;
  ikswitch::CollisionWorldOptions options;
  std::optional<CollisionWorld> world;
  CollisionQuery query;
  std::vector<Sample> all, free;

  Cell(const std::string& arm, MeshCollision mode, bool table) {
    coldLoadMs(arm);  // the first load of the meshes, timed once
    const auto m = armModel(arm);
    ikswitch::ModelOptions o;
    o.mesh_collision = mode;
    for (double y : {-0.536, 0.536}) arms.emplace_back(m.path, m.base, m.tip, translation(0, y, 0), o);
    object = RigidBody::fromUrdfFile(urdf("lshape.urdf"));
    env.emplace_back(RigidBody::fromUrdfFile(urdf("workcell.urdf")), Pose::Identity());
    if (table) {
      ikswitch::ModelOptions to;
      to.mesh_collision = mode;
      env.emplace_back(RigidBody::fromUrdfFile(sitePackages() + "/pybullet_data/table/table.urdf", to),
                       translation(0.7, 0, -0.62));
    }
    options.arm_names = {"left", "right"};
    options.grasp_links = m.grasp_links;
    world.emplace(arms, object, env, options);
    query.holding = {true, false};
    std::mt19937 rng(kSeed + 1);
    CollisionWorkspace ws(*world);
    for (size_t k = 0; k < 100 * kPool && (all.size() < kPool || free.size() < kPool); ++k) {
      Sample s;
      s.q = {randomQ(arms[0], rng), randomQ(arms[1], rng)};
      s.object = arms[0].fk(s.q[0]) * translation(0, 0, 0.05);
      const bool hit = world->inCollision(ws, s.q, &s.object, query);
      if (all.size() < kPool) all.push_back(s);
      if (!hit && free.size() < kPool) free.push_back(s);
    }
  }

  static const Cell& get(const std::string& arm, MeshCollision mode, bool table = false) {
    static std::map<std::tuple<std::string, MeshCollision, bool>, std::unique_ptr<Cell>> cells;
    auto& c = cells[{arm, mode, table}];
    if (!c) c = std::make_unique<Cell>(arm, mode, table);
    return *c;
  }
};

bool ready(benchmark::State& state) {
  if (!sitePackages().empty()) return true;
  state.SkipWithError("set IKSWITCH_SITE_PACKAGES to the folder holding pybullet_data and cmeel.prefix");
  return false;
}

void runValidity(benchmark::State& state, const Cell& c, const std::vector<Cell::Sample>& pool) {
  if (pool.empty()) {
    state.SkipWithError("no samples");
    return;
  }
  CollisionWorkspace ws(*c.world);
  size_t i = 0;
  double hits = 0;
  for (auto _ : state) {
    const bool hit = c.world->inCollision(ws, pool[i].q, &pool[i].object, c.query);
    hits += hit ? 1 : 0;
    benchmark::DoNotOptimize(hit);
    if (++i == pool.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["collision_fraction"] = benchmark::Counter(hits, benchmark::Counter::kAvgIterations);
  state.counters["checked_pairs"] = static_cast<double>(c.world->checkedPairs(c.query).size());
}

MeshCollision modeOf(int64_t m) { return m == 0 ? MeshCollision::Convex : MeshCollision::Bvh; }
std::string armOf(int64_t a) { return a == 0 ? "ur5" : "panda"; }

void label(benchmark::State& state) {
  state.SetLabel(armOf(state.range(0)) + "/" + ikswitch::meshCollisionName(modeOf(state.range(1))));
}

void BM_Validity(benchmark::State& state) {
  if (!ready(state)) return;
  const auto& c = Cell::get(armOf(state.range(0)), modeOf(state.range(1)));
  runValidity(state, c, c.all);
  label(state);
}

void BM_ValidityFree(benchmark::State& state) {
  if (!ready(state)) return;
  const auto& c = Cell::get(armOf(state.range(0)), modeOf(state.range(1)));
  runValidity(state, c, c.free);
  label(state);
}

void BM_ValidityTable(benchmark::State& state) {
  if (!ready(state)) return;
  const auto& c = Cell::get(armOf(state.range(0)), modeOf(state.range(1)), true);
  runValidity(state, c, c.all);
  label(state);
}

void BM_BuildWorld(benchmark::State& state) {
  if (!ready(state)) return;
  const auto& c = Cell::get(armOf(state.range(0)), modeOf(state.range(1)));
  for (auto _ : state) {
    CollisionWorld w(c.arms, c.object, c.env, c.options);
    benchmark::DoNotOptimize(&w);
  }
  label(state);
}

void BM_LoadArm(benchmark::State& state) {
  if (!ready(state)) return;
  const auto m = armModel(armOf(state.range(0)));
  state.counters["cold_load_ms"] = coldLoadMs(armOf(state.range(0)));
  for (auto _ : state) {
    Arm a(m.path, m.base, m.tip);
    benchmark::DoNotOptimize(&a);
  }
  state.SetLabel(armOf(state.range(0)));
}

// Arguments: {arm (0 UR5, 1 Panda), mode (0 convex, 1 BVH)}.
BENCHMARK(BM_Validity)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValidityFree)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValidityTable)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BuildWorld)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadArm)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
