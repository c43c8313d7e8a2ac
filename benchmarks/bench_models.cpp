// Micro-benchmarks of robot descriptions with mesh collision geometry: the
// validity check of a two-arm cell and the cost of building its collision world,
// for each way of checking meshes (MeshCollision::Convex, one hull per mesh, and
// MeshCollision::Bvh, the meshes as given, the default), against the VS060 cell of
// primitives measured in the same run.
//
// Models (from PyPI, found at configure time by cmake/IkswitchRobotData.cmake; see
// tests/cpp/robot_models.hpp):
//   UR5    example-robot-data  ur_description/urdf/ur5_robot.urdf, base_link -> tool0
//   Panda  pybullet_data       franka_panda/panda.urdf, panda_link0 -> panda_hand (fingers at 0)
//   iiwa   pybullet_data       kuka_iiwa/model.urdf (the hull figures only)
//   VS060  urdf/denso_vs060.urdf (primitives), the reference
// The cell is bench_kinematics.cpp's (BM_ValidityCheck): bases at (0, -0.536, 0) and
// (0, 0.536, 0), the object urdf/lshape.urdf held by the first arm, the environment
// urdf/workcell.urdf; the VS060 holds the object at its tcp as there, the others 5 cm
// beyond their tip (their last link and fingers may touch it). A variant adds
// pybullet_data's table/table.urdf (a mesh environment with scale) at x = 0.7.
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
//
// After the runs, a summary prints the default mode's validity checks as multiples of
// the VS060 cell's time in this run (the target: within 3x of its 3.1 us), and, for one
// arm alone on 3000 configurations uniform in the limits, how many of those free with
// the meshes as given the convex hulls call colliding (the reason hulls are not the default).
#include <benchmark/benchmark.h>

#include <ikswitch/collision/collision_world.hpp>
#include <ikswitch/model/arm.hpp>
#include <ikswitch/model/geometry.hpp>

#include <chrono>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "robot_models.hpp"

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
/// The VS060 cell's validity check in the README's Benchmarks table (us).
constexpr double kVs060ReferenceUs = 3.1;

std::string urdf(const std::string& name) { return std::string(IKSWITCH_URDF_DIR) + "/" + name; }

Pose translation(double x, double y, double z) {
  Pose T = Pose::Identity();
  T.translation() << x, y, z;
  return T;
}

struct ArmModel {
  std::string path, base, tip;
  std::optional<std::vector<std::string>> grasp_links;  // unset: CollisionWorldOptions' default
  double hold_offset = 0.05;                              // object this far beyond the tip (m)
};

ArmModel armModel(const std::string& name) {
  if (name == "ur5")
    return {robots::erd("ur_description/urdf/ur5_robot.urdf"), "base_link", "tool0",
            std::vector<std::string>{"wrist_3_link"}};
  if (name == "panda")
    return {robots::pybullet("franka_panda/panda.urdf"), "panda_link0", "panda_hand",
            std::vector<std::string>{"panda_hand", "panda_leftfinger", "panda_rightfinger"}};
  if (name == "iiwa")
    return {robots::pybullet("kuka_iiwa/model.urdf"), "lbr_iiwa_link_0", "lbr_iiwa_link_7",
            std::vector<std::string>{"lbr_iiwa_link_7"}};
  return {urdf("denso_vs060.urdf"), "base_link", "tcp", std::nullopt, 0.0};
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
      env.emplace_back(RigidBody::fromUrdfFile(robots::pybullet("table/table.urdf"), to), translation(0.7, 0, -0.62));
    }
    options.arm_names = {"left", "right"};
    if (m.grasp_links) options.grasp_links = *m.grasp_links;
    world.emplace(arms, object, env, options);
    query.holding = {true, false};
    std::mt19937 rng(kSeed + 1);  // bench_kinematics.cpp's draws
    CollisionWorkspace ws(*world);
    for (size_t k = 0; k < 100 * kPool && (all.size() < kPool || free.size() < kPool); ++k) {
      Sample s;
      s.q = {robots::randomQ(arms[0], rng), robots::randomQ(arms[1], rng)};
      s.object = arms[0].fk(s.q[0]) * translation(0, 0, m.hold_offset);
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
  if (robots::available()) return true;
  state.SkipWithError("example-robot-data / pybullet_data not found at configure time (cmake/IkswitchRobotData.cmake)");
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
std::string armOf(int64_t a) { return a == 0 ? "ur5" : a == 1 ? "panda" : "vs060"; }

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

// Arguments: {arm (0 UR5, 1 Panda, 2 VS060), mode (0 convex, 1 BVH)}; the VS060 has no meshes.
BENCHMARK(BM_Validity)->ArgsProduct({{0, 1}, {0, 1}})->Args({2, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValidityFree)->ArgsProduct({{0, 1}, {0, 1}})->Args({2, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValidityTable)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BuildWorld)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadArm)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// The console output, and each run's CPU time per iteration in microseconds by name.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> cpu_us;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs)
      if (!r.error_occurred && r.run_type == Run::RT_Iteration)
        cpu_us[r.benchmark_name()] = r.GetAdjustedCPUTime() * multiplier(r.time_unit);
    ConsoleReporter::ReportRuns(runs);
  }

 private:
  static double multiplier(benchmark::TimeUnit u) {
    switch (u) {
      case benchmark::kNanosecond: return 1e-3;
      case benchmark::kMicrosecond: return 1.0;
      case benchmark::kMillisecond: return 1e3;
      case benchmark::kSecond: return 1e6;
    }
    return 1.0;
  }
};

/// One arm alone, `n` configurations uniform in the limits: {free with the meshes
/// as given, of those colliding when checked as hulls}.
std::pair<int, int> hullFalseCollisions(const std::string& name, int n) {
  const auto m = armModel(name);
  ikswitch::CollisionWorldOptions o;
  o.grasp_links = {};
  ikswitch::ModelOptions bvh, convex;
  bvh.mesh_collision = MeshCollision::Bvh;
  convex.mesh_collision = MeshCollision::Convex;
  const CollisionWorld wb({Arm(m.path, m.base, m.tip, Pose::Identity(), bvh)}, std::nullopt, {}, o);
  const CollisionWorld wc({Arm(m.path, m.base, m.tip, Pose::Identity(), convex)}, std::nullopt, {}, o);
  CollisionWorkspace sb(wb), sc(wc);
  std::mt19937 rng(kSeed + 7);
  int free = 0, hull_hits = 0;
  for (int k = 0; k < n; ++k) {
    const std::vector<Eigen::VectorXd> q{robots::randomQ(wb.arms()[0], rng)};
    if (wb.inCollision(sb, q, nullptr)) continue;
    ++free;
    hull_hits += wc.inCollision(sc, q, nullptr) ? 1 : 0;
  }
  return {free, hull_hits};
}

void printSummary(const RecordingReporter& rep) {
  auto get = [&](const std::string& name) {
    auto it = rep.cpu_us.find(name);
    return it == rep.cpu_us.end() ? -1.0 : it->second;
  };
  const double ref_all = get("BM_Validity/2/1"), ref_free = get("BM_ValidityFree/2/1");
  std::printf("\nValidity check, 2 arms + held object + environment, meshes checked as given (the default),\n"
              "CPU time per check in this run and as a multiple of the VS060 cell's in this run (the target:\n"
              "within 3x of its %.1f us, measured on an idle machine):\n", kVs060ReferenceUs);
  if (ref_all > 0)
    std::printf("  two VS060 (primitives):  all samples %6.2f us, collision-free %6.2f us\n", ref_all, ref_free);
  for (const auto& [arm, label] : {std::pair<std::string, std::string>{"1", "two Pandas"}, {"0", "two UR5"}}) {
    const double all = get("BM_Validity/" + arm + "/1"), free = get("BM_ValidityFree/" + arm + "/1");
    if (all < 0 || ref_all <= 0) continue;
    const double ra = all / ref_all, rf = free > 0 && ref_free > 0 ? free / ref_free : -1;
    std::printf("  %-24s all samples %6.2f us = %4.1fx, collision-free %6.2f us = %4.1fx: %s\n", (label + ":").c_str(),
                all, ra, free, rf, ra <= 3 && rf <= 3 && rf > 0 ? "within 3x" : "not within 3x");
    std::printf("  %-24s (against the %.1f us themselves: %4.1fx and %4.1fx)\n", "", kVs060ReferenceUs,
                all / kVs060ReferenceUs, free / kVs060ReferenceUs);
  }
  if (!robots::available()) return;
  constexpr int kConfigurations = 3000;
  std::printf("\nOne arm alone, %d configurations uniform in the limits: of those free with the meshes as\n"
              "given, the share its convex hulls call colliding (why hulls are not the default):\n",
              kConfigurations);
  for (const std::string arm : {"ur5", "panda", "iiwa"}) {
    const auto [free, hits] = hullFalseCollisions(arm, kConfigurations);
    std::printf("  %-6s %4d free, %4d of them colliding as hulls (%.1f%%)\n", arm.c_str(), free, hits,
                free ? 100.0 * hits / free : 0.0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  printSummary(reporter);
  benchmark::Shutdown();
  return 0;
}
