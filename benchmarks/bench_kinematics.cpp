// Micro-benchmarks of the per-call cost of the ikswitch queries a planner runs
// in its inner loops, on the Denso VS060 (urdf/denso_vs060.urdf, base_link -> tcp):
//
//   BM_Fk                 Arm::fk, world tip pose.
//   BM_Jacobian           Arm::jacobian, 6 x 6 world-frame geometric Jacobian.
//   BM_IkAllSolutions     Arm::ik(pose): every analytic solution within the limits
//                         (2*pi shifts included) of poses reached by fk; counter
//                         `mean_solutions` is the mean number of solutions per pose.
//   BM_DiffIkStep         Arm::diffIk from q towards fk(q + 0.01 rad on every joint),
//                         one tracking step; counters: mean iterations, converged fraction.
//   BM_ValidityCheck      one full CollisionWorld::inCollision of a composite configuration
//                         of the two-arm workcell (VS060 at (0, -0.536, 0) and (0, 0.536, 0),
//                         object urdf/lshape.urdf held by the left arm at its tcp,
//                         environment urdf/workcell.urdf), reusable CollisionWorkspace,
//                         first-hit exit; counter `collision_fraction`.
//   BM_ValidityCheckFree  the same on collision-free samples only: every checked pair is
//                         visited (the worst case, and the common one for a planner's edges).
//   BM_ValidityCheckColliding  the same on colliding samples only (exit at the first hit).
//   BM_ValidityCheckFreeClearance  BM_ValidityCheckFree with a 3 mm clearance (the planner's
//                         default): pairs whose widened boxes overlap get a distance query;
//                         counter `collision_fraction`: the samples nearer than 3 mm.
//
// Other arm families, read from their own URDFs (tests/cpp/robot_models.hpp;
// skipped when example-robot-data or pybullet_data were not found at configure time):
//   BM_IkFamily/<arm>     Arm::ik(pose, out) of poses reached by fk, `out` kept between
//                         calls (its joint vectors reused): closed form for UR3/UR5/UR10
//                         (three parallel axes; "ur5" has +-2 pi limits, so 2*pi copies
//                         multiply the 8 branches, "ur5_joint_limited" +-pi), Z1, Kinova
//                         Jaco 2 (OPW, continuous joints), the
//                         default redundancy grid for Panda and iiwa (7 DOF: 8 values of
//                         the held joint x up to 8 branches), numeric for xArm6.
//   BM_IkNumeric/<arm>    Arm::ikNumeric (KDL LMA, 64 random starts; 7 DOF: 64 per grid
//                         value) on 50 poses; counter `found_fraction`: the share of the
//                         closed-form solutions (2*pi copies included) that it finds.
//   BM_IkCombinations/<arm>  ClosedChainSystem::ikCombinations for two such arms holding a
//                         bar: the IK of both arms and one validity check (meshes as given)
//                         per combination of their solutions; counters `candidates`: the
//                         combinations checked, `combinations`: the collision-free ones returned.
//
// Each benchmark cycles through a pool of 1000 inputs drawn once, uniformly within the
// joint limits, from std::mt19937 with a fixed seed, so runs are reproducible.
// Times are per call (one iteration = one query), in microseconds; items/s = calls/s.
#include <benchmark/benchmark.h>

#include <ikswitch/model/arm.hpp>
#include <ikswitch/collision/collision_world.hpp>
#include <ikswitch/model/closed_chain_system.hpp>
#include <ikswitch/model/geometry.hpp>
#include <ikswitch/stage2/static_equilibrium.hpp>

#include <cmath>
#include <map>
#include <memory>

#include "robot_models.hpp"

#include <optional>
#include <random>
#include <string>
#include <vector>

namespace {

using ikswitch::Arm;
using ikswitch::CollisionQuery;
using ikswitch::CollisionWorld;
using ikswitch::CollisionWorkspace;
using ikswitch::Pose;

constexpr size_t kPool = 1000;
constexpr unsigned kSeed = 20240611;

std::string urdf(const std::string& name) { return std::string(IKSWITCH_URDF_DIR) + "/" + name; }

Pose translation(double x, double y, double z) {
  Pose T = Pose::Identity();
  T.translation() << x, y, z;
  return T;
}

Arm vs060(const Pose& base = Pose::Identity()) { return Arm(urdf("denso_vs060.urdf"), "base_link", "tcp", base); }

Eigen::VectorXd randomQ(const Arm& arm, std::mt19937& rng, double margin = 0.0) {
  Eigen::VectorXd q(arm.dof());
  for (int i = 0; i < arm.dof(); ++i)
    q[i] = std::uniform_real_distribution<double>(arm.lower()[i] + margin, arm.upper()[i] - margin)(rng);
  return q;
}

// The single-arm inputs, built on first use.
struct ArmData {
  Arm arm = vs060();
  std::vector<Eigen::VectorXd> q;        // random within limits
  std::vector<Pose> poses;               // fk(q)
  std::vector<Eigen::VectorXd> q_track;  // within limits minus 0.01
  std::vector<Pose> track_targets;       // fk(q_track + 0.01)
  ArmData() {
    std::mt19937 rng(kSeed);
    for (size_t k = 0; k < kPool; ++k) {
      q.push_back(randomQ(arm, rng));
      poses.push_back(arm.fk(q.back()));
    }
    for (size_t k = 0; k < kPool; ++k) {
      q_track.push_back(randomQ(arm, rng, 0.01));
      track_targets.push_back(arm.fk((q_track.back().array() + 0.01).matrix()));
    }
  }
  static const ArmData& get() {
    static const ArmData d;
    return d;
  }
};

// The two-arm workcell and its composite configurations.
struct WorkcellData {
  struct Sample {
    std::vector<Eigen::VectorXd> q;  // {q_left, q_right}
    Pose object;                     // left tcp pose: the object sits in the left gripper
  };
  CollisionWorld world;
  CollisionQuery query;
  std::vector<Sample> all;   // kPool random samples
  std::vector<Sample> free;  // kPool collision-free samples (drawn until that many are found)
  std::vector<Sample> colliding;  // the colliding samples of `all`
  double pool_collision_fraction = 0.0;
  size_t free_draws = 0;     // samples drawn to find the free ones

  static CollisionWorld makeWorld() {
    std::vector<Arm> arms{vs060(translation(0, -0.536, 0)), vs060(translation(0, 0.536, 0))};
    std::optional<ikswitch::RigidBody> object = ikswitch::RigidBody::fromUrdfFile(urdf("lshape.urdf"));
    std::vector<std::pair<ikswitch::RigidBody, Pose>> env{
        {ikswitch::RigidBody::fromUrdfFile(urdf("workcell.urdf")), Pose::Identity()}};
    ikswitch::CollisionWorldOptions opt;
    opt.arm_names = {"left", "right"};
    return CollisionWorld(arms, object, env, opt);
  }

  WorkcellData() : world(makeWorld()) {
    query.holding = {true, false};
    std::mt19937 rng(kSeed + 1);
    CollisionWorkspace ws(world);
    auto draw = [&] {
      Sample s;
      s.q = {randomQ(world.arms()[0], rng), randomQ(world.arms()[1], rng)};
      s.object = world.arms()[0].fk(s.q[0]);
      return s;
    };
    size_t hits = 0;
    for (size_t k = 0; k < kPool; ++k) {
      all.push_back(draw());
      if (world.inCollision(ws, all.back().q, &all.back().object, query)) {
        ++hits;
        colliding.push_back(all.back());
      }
    }
    pool_collision_fraction = static_cast<double>(hits) / kPool;
    for (const auto& s : all)
      if (!world.inCollision(ws, s.q, &s.object, query)) free.push_back(s);
    free_draws = kPool;
    while (free.size() < kPool && free_draws < 1000 * kPool) {
      Sample s = draw();
      ++free_draws;
      if (!world.inCollision(ws, s.q, &s.object, query)) free.push_back(std::move(s));
    }
  }
  static const WorkcellData& get() {
    static const WorkcellData d;
    return d;
  }
};

void BM_Fk(benchmark::State& state) {
  const auto& d = ArmData::get();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(d.arm.fk(d.q[i]));
    if (++i == d.q.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Jacobian(benchmark::State& state) {
  const auto& d = ArmData::get();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(d.arm.jacobian(d.q[i]));
    if (++i == d.q.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_IkAllSolutions(benchmark::State& state) {
  const auto& d = ArmData::get();
  size_t i = 0;
  double solutions = 0;
  for (auto _ : state) {
    auto sols = d.arm.ik(d.poses[i]);
    solutions += static_cast<double>(sols.size());
    benchmark::DoNotOptimize(sols.data());
    if (++i == d.poses.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["mean_solutions"] = benchmark::Counter(solutions, benchmark::Counter::kAvgIterations);
}

void BM_DiffIkStep(benchmark::State& state) {
  const auto& d = ArmData::get();
  size_t i = 0;
  double iterations = 0, converged = 0;
  for (auto _ : state) {
    const auto r = d.arm.diffIk(d.track_targets[i], d.q_track[i]);
    iterations += r.iterations;
    converged += r.status == ikswitch::DiffIkResult::Status::Converged ? 1 : 0;
    benchmark::DoNotOptimize(r.q.data());
    if (++i == d.q_track.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["mean_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["converged_fraction"] = benchmark::Counter(converged, benchmark::Counter::kAvgIterations);
}

void runValidity(benchmark::State& state, const std::vector<WorkcellData::Sample>& pool, double clearance = -1.0) {
  const auto& d = WorkcellData::get();
  if (pool.empty()) {
    state.SkipWithError("no samples");
    return;
  }
  CollisionWorkspace ws(d.world);
  CollisionQuery query = d.query;
  query.clearance = clearance;
  size_t i = 0;
  double hits = 0;
  for (auto _ : state) {
    const bool hit = d.world.inCollision(ws, pool[i].q, &pool[i].object, query);
    hits += hit ? 1 : 0;
    benchmark::DoNotOptimize(hit);
    if (++i == pool.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["collision_fraction"] = benchmark::Counter(hits, benchmark::Counter::kAvgIterations);
  state.counters["pool"] = static_cast<double>(pool.size());
  state.counters["checked_pairs"] = static_cast<double>(d.world.checkedPairs(d.query).size());
}

void BM_ValidityCheck(benchmark::State& state) {
  const auto& d = WorkcellData::get();
  runValidity(state, d.all);
}

void BM_ValidityCheckFree(benchmark::State& state) {
  const auto& d = WorkcellData::get();
  runValidity(state, d.free);
  state.counters["free_fraction_of_draws"] = static_cast<double>(d.free.size()) / static_cast<double>(d.free_draws);
}

void BM_ValidityCheckColliding(benchmark::State& state) {
  const auto& d = WorkcellData::get();
  runValidity(state, d.colliding);
}

// Arms of other families and poses reached by fk.
struct FamilyData {
  Arm arm;
  std::vector<Pose> poses;
  explicit FamilyData(Arm a) : arm(std::move(a)) {
    std::mt19937 rng(kSeed + 2);
    for (size_t k = 0; k < kPool; ++k) poses.push_back(arm.fk(robots::randomQ(arm, rng)));
  }
  static const FamilyData& get(const std::string& name) {
    static std::map<std::string, std::unique_ptr<FamilyData>> cache;
    auto& d = cache[name];
    if (!d) {
      if (name == "vs060") d = std::make_unique<FamilyData>(vs060());
      else if (name == "panda") d = std::make_unique<FamilyData>(robots::panda());
      else if (name == "iiwa") d = std::make_unique<FamilyData>(robots::iiwa());
      else if (name == "z1") d = std::make_unique<FamilyData>(robots::z1());
      else if (name == "xarm6") d = std::make_unique<FamilyData>(robots::xarm6());
      else if (name == "jaco") d = std::make_unique<FamilyData>(robots::jaco());
      else d = std::make_unique<FamilyData>(robots::ur(name));
    }
    return *d;
  }
};

void BM_IkFamily(benchmark::State& state, const std::string& name) {
  if (name != "vs060" && !robots::available()) {
    state.SkipWithError("robot data not found at configure time");
    return;
  }
  const auto& d = FamilyData::get(name);
  const size_t pool = d.arm.hasAnalyticIk() ? d.poses.size() : 20;  // the numeric solver is slow
  size_t i = 0;
  double solutions = 0;
  std::vector<Eigen::VectorXd> sols;  // reused, as a planner's loop would
  for (auto _ : state) {
    d.arm.ik(d.poses[i], sols);
    solutions += static_cast<double>(sols.size());
    benchmark::DoNotOptimize(sols.data());
    if (++i == pool) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["mean_solutions"] = benchmark::Counter(solutions, benchmark::Counter::kAvgIterations);
  state.counters["analytic"] = d.arm.hasAnalyticIk() ? 1 : 0;
}

void BM_IkNumeric(benchmark::State& state, const std::string& name) {
  if (name != "vs060" && !robots::available()) {
    state.SkipWithError("robot data not found at configure time");
    return;
  }
  const auto& d = FamilyData::get(name);
  constexpr size_t kPoses = 50;
  size_t i = 0;
  double found = 0, reference = 0, numeric = 0;
  for (auto _ : state) {
    auto sols = d.arm.ikNumeric(d.poses[i], 64, static_cast<unsigned>(i + 1));
    state.PauseTiming();
    numeric += static_cast<double>(sols.size());
    if (d.arm.hasAnalyticIk()) {
      const auto all = d.arm.ikAnalytic(d.poses[i]);
      reference += static_cast<double>(all.size());
      for (const auto& a : all)
        for (const auto& s : sols)
          if ((a - s).cwiseAbs().maxCoeff() < 1e-6) {
            found += 1;
            break;
          }
    }
    state.ResumeTiming();
    if (++i == kPoses) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["mean_solutions"] = benchmark::Counter(numeric, benchmark::Counter::kAvgIterations);
  if (reference > 0) {
    state.counters["analytic_solutions"] = benchmark::Counter(reference, benchmark::Counter::kAvgIterations);
    state.counters["found_fraction"] = found / reference;
  }
}

void BM_IkCombinations(benchmark::State& state, const std::string& name) {
  if (!robots::available()) {
    state.SkipWithError("robot data not found at configure time");
    return;
  }
  const Arm arm = FamilyData::get(name).arm;
  std::vector<Arm> arms{arm.withBasePose(translation(0, -0.45, 0)), arm.withBasePose(translation(0, 0.45, 0))};
  const auto bar = ikswitch::RigidBody::fromUrdfString(R"(<robot name="bar"><link name="bar">
      <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
      <collision><geometry><box size="0.04 0.5 0.04"/></geometry></collision></link></robot>)");
  Pose g0 = Pose::Identity(), g1 = Pose::Identity();
  g0.linear() = Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitX()).toRotationMatrix();
  g1.linear() = g0.linear();
  g0.translation() << 0, -0.2, 0;
  g1.translation() << 0, 0.2, 0;
  ikswitch::CollisionWorldOptions copt;
  copt.arm_names = {"left", "right"};
  if (name == "panda")  // the links that touch the bar where they hold it
    copt.grasp_links = {"panda_hand", "panda_leftfinger", "panda_rightfinger"};
  else if (name == "iiwa")
    copt.grasp_links = {"lbr_iiwa_link_7"};
  else
    copt.grasp_links = {"wrist_3_link", "ee_link"};
  const ikswitch::ClosedChainSystem sys(arms, bar, {g0, g1}, {}, {}, copt);
  CollisionWorkspace ws(sys.world());
  std::vector<Pose> poses;  // bar poses in front of both arms, random heights and yaw
  std::mt19937 rng(kSeed + 3);
  for (int k = 0; k < 50; ++k) {
    Pose T = translation(std::uniform_real_distribution<double>(0.3, 0.6)(rng), 0,
                         std::uniform_real_distribution<double>(0.1, 0.6)(rng));
    T.linear() = Eigen::AngleAxisd(std::uniform_real_distribution<double>(-0.3, 0.3)(rng), Eigen::Vector3d::UnitZ())
                     .toRotationMatrix();
    poses.push_back(T);
  }
  const std::vector<Eigen::VectorXd> ref(2, Eigen::VectorXd::Zero(arm.dof()));
  double candidates = 0;  // per pose: the product of the arms' solutions within the margin
  for (const auto& T : poses) {
    double n = 1;
    for (int a = 0; a < 2; ++a) {
      double within = 0;
      for (const auto& s : sys.arm(a).ik(sys.tcpTarget(a, T)))
        within += ((s - sys.arm(a).lower()).array() > 1e-3).all() && ((sys.arm(a).upper() - s).array() > 1e-3).all();
      n *= within;
    }
    candidates += n;
  }
  size_t i = 0;
  double combos = 0;
  for (auto _ : state) {
    const auto c = sys.ikCombinations(ws, poses[i], ref, 1e-3);
    combos += static_cast<double>(c.size());
    benchmark::DoNotOptimize(c.data());
    if (++i == poses.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["combinations"] = benchmark::Counter(combos, benchmark::Counter::kAvgIterations);
  state.counters["candidates"] = candidates / static_cast<double>(poses.size());
}

void BM_ValidityCheckFreeClearance(benchmark::State& state) {
  const auto& d = WorkcellData::get();
  runValidity(state, d.free, 0.003);
}

}  // namespace

BENCHMARK_CAPTURE(BM_IkFamily, vs060, std::string("vs060"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkFamily, ur3, std::string("ur3"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkFamily, ur5, std::string("ur5"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkFamily, ur5_joint_limited, std::string("ur5_joint_limited"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkFamily, ur10, std::string("ur10"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkFamily, z1, std::string("z1"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkFamily, jaco, std::string("jaco"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkFamily, panda, std::string("panda"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkFamily, iiwa, std::string("iiwa"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkFamily, xarm6, std::string("xarm6"))->Unit(benchmark::kMicrosecond)->Iterations(20);
BENCHMARK_CAPTURE(BM_IkNumeric, vs060, std::string("vs060"))->Unit(benchmark::kMillisecond)->Iterations(50);
BENCHMARK_CAPTURE(BM_IkNumeric, ur5_joint_limited, std::string("ur5_joint_limited"))->Unit(benchmark::kMillisecond)->Iterations(50);
BENCHMARK_CAPTURE(BM_IkNumeric, ur5, std::string("ur5"))->Unit(benchmark::kMillisecond)->Iterations(50);
BENCHMARK_CAPTURE(BM_IkNumeric, z1, std::string("z1"))->Unit(benchmark::kMillisecond)->Iterations(50);
BENCHMARK_CAPTURE(BM_IkNumeric, jaco, std::string("jaco"))->Unit(benchmark::kMillisecond)->Iterations(50);
BENCHMARK_CAPTURE(BM_IkNumeric, panda, std::string("panda"))->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK_CAPTURE(BM_IkNumeric, iiwa, std::string("iiwa"))->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK_CAPTURE(BM_IkNumeric, xarm6, std::string("xarm6"))->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK_CAPTURE(BM_IkCombinations, panda, std::string("panda"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkCombinations, iiwa, std::string("iiwa"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkCombinations, ur5_joint_limited, std::string("ur5_joint_limited"))->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_Fk)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Jacobian)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkAllSolutions)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DiffIkStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValidityCheck)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValidityCheckFree)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValidityCheckColliding)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ValidityCheckFreeClearance)->Unit(benchmark::kMicrosecond);

// One static-equilibrium LP (Clp) of stage 2: a cube balanced on an edge (2 support
// contacts) and held by one top-down grasp, 49 columns and 12 rows.
void BM_StaticEquilibrium(benchmark::State& state) {
  using Eigen::Vector3d;
  const double dist = 0.2 / std::sqrt(2.0), elev = 75.0 * M_PI / 180.0;
  const Vector3d com(dist * std::cos(elev), 0, dist * std::sin(elev));
  const std::vector<ikswitch::SupportContact> edge{{Vector3d(0, -0.1, 0), Vector3d::UnitZ(), 0.5},
                                                   {Vector3d(0, 0.1, 0), Vector3d::UnitZ(), 0.5}};
  ikswitch::GraspContactModel g;
  g.tcp = ikswitch::Pose::Identity();
  g.tcp.linear().col(1) = Vector3d::UnitY();
  g.tcp.linear().col(2) = -Vector3d::UnitZ();
  g.tcp.linear().col(0) = Vector3d::UnitY().cross(-Vector3d::UnitZ());
  g.tcp.translation() = com;
  g.half_width = 0.1;
  for (auto _ : state) benchmark::DoNotOptimize(ikswitch::checkStaticEquilibrium(1.0, com, edge, {g}).feasible);
}
BENCHMARK(BM_StaticEquilibrium)->Unit(benchmark::kMicrosecond);

// BENCHMARK_MAIN with the input pools built up front, outside every timed (and
// profiled: valgrind --toggle-collect='*BM_*') benchmark function.
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  ArmData::get();
  WorkcellData::get();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
