// The search trees on their own (constructed trees, no planner) and after a
// planner run: the invariants of the structure, and tree reorganisation after a
// failed IK switch (Xian et al., RA-L 2017, section IV-C) on the paper's case,
// on a failure in the goal tree, on random trees, and in planner-grown trees
// where stage 2 fails.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/stage1/ikswitch_planner.hpp>
#include <ikswitch/stage1/search_trees.hpp>
#include <ompl/geometric/SimpleSetup.h>

#include <algorithm>
#include <random>
#include <set>

#include "../lshape_fixture.hpp"

using ikswitch::CompositeConfig;
using ikswitch::PathPiece;
using ikswitch::ReorganizeStatus;
using ikswitch::SearchTrees;
using ikswitch::TreeVertex;

namespace {

bool same(const CompositeConfig& a, const CompositeConfig& b) {
  if (a.object.matrix() != b.object.matrix() || a.q.size() != b.q.size()) return false;
  for (size_t i = 0; i < a.q.size(); ++i)
    if (a.q[i] != b.q[i]) return false;
  return true;
}

bool same(const PathPiece& a, const PathPiece& b) {
  if (a.is_switch != b.is_switch || a.arms != b.arms || a.times != b.times || a.configs.size() != b.configs.size())
    return false;
  for (size_t k = 0; k < a.configs.size(); ++k)
    if (!same(a.configs[k], b.configs[k])) return false;
  return true;
}

bool same(const std::vector<PathPiece>& a, const std::vector<PathPiece>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k)
    if (!same(a[k], b[k])) return false;
  return true;
}

bool same(const TreeVertex& a, const TreeVertex& b) {
  return same(a.c, b.c) && a.parent == b.parent && a.tree == b.tree && a.switches == b.switches && same(a.edge, b.edge);
}

// A two-arm configuration with one joint per arm, the object at (x, y, 0).
CompositeConfig cfg(double x, double y, double q0, double q1) {
  CompositeConfig c;
  c.q = {Eigen::VectorXd::Constant(1, q0), Eigen::VectorXd::Constant(1, q1)};
  c.object = ikswitch::Pose::Identity();
  c.object.translation() << x, y, 0;
  return c;
}

// A transfer from `a` to `b` through their midpoint.
PathPiece transfer(const CompositeConfig& a, const CompositeConfig& b) {
  CompositeConfig mid = a;
  mid.object.translation() = 0.5 * (a.object.translation() + b.object.translation());
  for (size_t i = 0; i < a.q.size(); ++i) mid.q[i] = 0.5 * (a.q[i] + b.q[i]);
  return ikswitch::transferPiece(a, {mid, b}, {0.5, 1.0});
}

// A child of `parent` moved by (dx, dy), then (if `with_switch`) arm `arm` switched.
int grow(SearchTrees& T, int parent, double dx, double dy, bool with_switch, int arm = 0) {
  const CompositeConfig& p = T.vertex(parent).c;
  CompositeConfig moved = p;
  moved.object.translation() += Eigen::Vector3d(dx, dy, 0);
  std::vector<PathPiece> edge{transfer(p, moved)};
  CompositeConfig end = moved;
  if (with_switch) {
    end.q[arm][0] += 1.0;
    edge.push_back(ikswitch::switchPiece(moved, end, {arm}));
  }
  return T.addVertex(parent, end, edge);
}

// Pieces join end to start; transfers are timed from 0; an IK switch keeps the
// object pose and moves only its arms.
void expectJoined(const std::vector<PathPiece>& pieces, const CompositeConfig& from, const CompositeConfig& to) {
  ASSERT_FALSE(pieces.empty());
  EXPECT_TRUE(same(pieces.front().configs.front(), from));
  EXPECT_TRUE(same(pieces.back().configs.back(), to));
  for (size_t k = 0; k < pieces.size(); ++k) {
    const PathPiece& m = pieces[k];
    if (k + 1 < pieces.size()) EXPECT_TRUE(same(m.configs.back(), pieces[k + 1].configs.front())) << "piece " << k;
    if (m.is_switch) {
      ASSERT_EQ(m.configs.size(), 2u);
      EXPECT_TRUE(m.configs[0].object.matrix() == m.configs[1].object.matrix());
      for (size_t i = 0; i < m.configs[0].q.size(); ++i)
        if (std::find(m.arms.begin(), m.arms.end(), static_cast<int>(i)) == m.arms.end())
          EXPECT_TRUE(m.configs[0].q[i] == m.configs[1].q[i]);
    } else {
      ASSERT_EQ(m.times.size(), m.configs.size());
      EXPECT_EQ(m.times.front(), 0.0);
      for (size_t j = 1; j < m.times.size(); ++j) EXPECT_GE(m.times[j], m.times[j - 1]);
    }
  }
}

// The structure's invariants: the parents form a forest whose roots are
// `roots`; each vertex is in its root's tree (and listed there, in id order);
// each edge runs from the parent's configuration to the vertex's, its pieces
// joined end to start; each vertex's switch count is the number of IK switches
// on its chain from the root (counted here along the parents).
void expectInvariants(const SearchTrees& T, const std::set<int>& roots) {
  std::vector<int> members[2];
  for (int v = 0; v < T.size(); ++v) {
    const TreeVertex& V = T.vertex(v);
    ASSERT_TRUE(V.tree == 0 || V.tree == 1);
    members[V.tree].push_back(v);
    int root = v, steps = 0, switches = 0;
    while (T.vertex(root).parent >= 0 && steps <= T.size()) {
      for (const auto& m : T.vertex(root).edge) switches += m.is_switch;
      root = T.vertex(root).parent;
      ++steps;
    }
    ASSERT_LE(steps, T.size()) << "vertex " << v << " is on a cycle";
    EXPECT_EQ(roots.count(root), 1u) << "vertex " << v << " hangs from " << root << ", not a root";
    EXPECT_EQ(V.tree, T.vertex(root).tree) << "vertex " << v;
    EXPECT_EQ(V.switches, switches) << "vertex " << v;
    if (V.parent < 0) {
      EXPECT_TRUE(V.edge.empty());
      EXPECT_EQ(V.switches, 0);
    } else {
      EXPECT_EQ(V.tree, T.vertex(V.parent).tree) << "vertex " << v;
      expectJoined(V.edge, T.vertex(V.parent).c, V.c);
    }
    const auto chain = T.chain(v);
    if (!chain.empty()) expectJoined(chain, T.vertex(root).c, V.c);
    for (const auto& m : chain) {
      if (!m.is_switch) continue;
      ASSERT_GE(m.owner, 0);
      const auto& e = T.vertex(m.owner).edge;
      EXPECT_TRUE(std::any_of(e.begin(), e.end(), [&](const PathPiece& p) { return same(p, m); }));
    }
  }
  EXPECT_EQ(T.members(0), members[0]);
  EXPECT_EQ(T.members(1), members[1]);
  for (int r : roots) EXPECT_EQ(T.vertex(r).parent, -1);
}

bool containsSwitch(const SearchTrees& T, const PathPiece& s) {
  for (const auto& v : T.vertices())
    for (const auto& m : v.edge)
      if (same(m, s)) return true;
  return false;
}

// The paper's case: a start tree s - v1 - v2 - v3 - v4 (v2 and v4 reached through
// IK switches) with a side branch v5 below v2 and another branch v6 from s, a
// goal tree g - u1 - u2 (u1 through a switch); the new vertex v4 connects to u2.
struct PaperCase {
  SearchTrees T;
  int s, v1, v2, v3, v4, v5, v6, g, u1, u2;
  std::set<int> roots;
  std::vector<PathPiece> u2_to_v4;
  PaperCase() {
    s = T.addRoot(0, cfg(0, 0, 0, 0));
    v1 = grow(T, s, 1, 0, false);
    v2 = grow(T, v1, 1, 0, true);
    v3 = grow(T, v2, 1, 0, false);
    v4 = grow(T, v3, 1, 0, true, 1);
    v5 = grow(T, v2, 0, 1, false);
    v6 = grow(T, s, -1, 0, true);
    g = T.addRoot(1, cfg(10, 0, 5, 5));
    u1 = grow(T, g, -2, 0, true, 1);
    u2 = grow(T, u1, -2, 0, false);
    roots = {s, g};
    u2_to_v4 = {transfer(T.vertex(u2).c, T.vertex(v4).c)};
  }
};

}  // namespace

TEST(SearchTrees, ConstructedTreesKeepTheInvariants) {
  PaperCase P;
  expectInvariants(P.T, P.roots);
  EXPECT_EQ(P.T.vertex(P.v4).switches, 2);
  EXPECT_EQ(P.T.vertex(P.u2).switches, 1);
  EXPECT_EQ(P.T.members(0), (std::vector<int>{P.s, P.v1, P.v2, P.v3, P.v4, P.v5, P.v6}));
  // The global path through the connection: start root to goal root, its IK
  // switches owned by v2, v4 and u1 in that order.
  const auto path = P.T.pathThrough(P.v4, P.u2, ikswitch::reversed(P.u2_to_v4));
  expectJoined(path, P.T.vertex(P.s).c, P.T.vertex(P.g).c);
  std::vector<int> owners;
  for (const auto& m : path)
    if (m.is_switch) owners.push_back(m.owner);
  EXPECT_EQ(owners, (std::vector<int>{P.v2, P.v4, P.u1}));
  // Nearest neighbours: by object distance plus the switch penalty, within the budget.
  P.T.setSwitchPenalty(0.0);
  EXPECT_EQ(P.T.nearest(0, P.T.vertex(P.v3).c.object, 2, 10), (std::vector<int>{P.v3, P.v2}));
  EXPECT_EQ(P.T.nearest(0, P.T.vertex(P.v3).c.object, 2, 0), (std::vector<int>{P.v1, P.s}));
  P.T.setSwitchPenalty(5.0);
  EXPECT_EQ(P.T.nearest(0, P.T.vertex(P.v3).c.object, 1, 10), (std::vector<int>{P.v1}));
  EXPECT_THROW(P.T.addVertex(99, cfg(0, 0, 0, 0), {}), ikswitch::InvalidInput);
}

TEST(SearchTrees, ReorganisationAfterAFailedSwitchInTheStartTree) {
  PaperCase P;
  auto& T = P.T;
  const auto before = T.vertices();
  const PathPiece failed_switch = before[P.v2].edge.back();
  ASSERT_TRUE(failed_switch.is_switch);
  // v2's switch fails: only the edge v1 -> v2 goes; v2's subtree (v3, v4, v5)
  // joins the goal tree through the connection u2 - v4, the chain v4 - v3 - v2
  // turned around.
  ASSERT_EQ(T.reorganize(P.v2, P.v4, P.u2, P.u2_to_v4), ReorganizeStatus::Moved);
  expectInvariants(T, P.roots);
  EXPECT_EQ(T.vertex(P.v4).parent, P.u2);
  EXPECT_EQ(T.vertex(P.v3).parent, P.v4);
  EXPECT_EQ(T.vertex(P.v2).parent, P.v3);
  EXPECT_EQ(T.vertex(P.v5).parent, P.v2);
  EXPECT_TRUE(same(T.vertex(P.v4).edge, P.u2_to_v4));
  EXPECT_TRUE(same(T.vertex(P.v3).edge, ikswitch::reversed(before[P.v4].edge)));
  EXPECT_TRUE(same(T.vertex(P.v2).edge, ikswitch::reversed(before[P.v3].edge)));
  EXPECT_TRUE(same(T.vertex(P.v5).edge, before[P.v5].edge));
  EXPECT_FALSE(containsSwitch(T, failed_switch));
  EXPECT_EQ(T.members(0), (std::vector<int>{P.s, P.v1, P.v6}));
  EXPECT_EQ(T.members(1), (std::vector<int>{P.v2, P.v3, P.v4, P.v5, P.g, P.u1, P.u2}));
  // Switch counts from the goal root: u1's switch, then v4's switch played backwards.
  EXPECT_EQ(T.vertex(P.v4).switches, 1);
  EXPECT_EQ(T.vertex(P.v3).switches, 2);
  EXPECT_EQ(T.vertex(P.v2).switches, 2);
  EXPECT_EQ(T.vertex(P.v5).switches, 2);
  for (int v : {P.s, P.v1, P.v6, P.g, P.u1, P.u2}) EXPECT_TRUE(same(T.vertex(v), before[v])) << v;
}

TEST(SearchTrees, ReorganisationAfterAFailedSwitchInTheGoalTree) {
  PaperCase P;
  auto& T = P.T;
  const auto before = T.vertices();
  // The grown vertex is u2 this time, connected from v4; u1's switch fails.
  const auto v4_to_u2 = ikswitch::reversed(P.u2_to_v4);
  ASSERT_EQ(T.reorganize(P.u1, P.u2, P.v4, v4_to_u2), ReorganizeStatus::Moved);
  expectInvariants(T, P.roots);
  EXPECT_EQ(T.vertex(P.u2).parent, P.v4);
  EXPECT_EQ(T.vertex(P.u1).parent, P.u2);
  EXPECT_TRUE(same(T.vertex(P.u1).edge, ikswitch::reversed(before[P.u2].edge)));
  EXPECT_EQ(T.members(1), (std::vector<int>{P.g}));
  EXPECT_EQ(T.vertex(P.u2).switches, 2);
  EXPECT_EQ(T.vertex(P.u1).switches, 2);
  EXPECT_FALSE(containsSwitch(T, before[P.u1].edge.back()));
}

TEST(SearchTrees, NothingMovesWithoutAFailedEdgeOnTheConnection) {
  PaperCase P;
  auto& T = P.T;
  const auto before = T.vertices();
  EXPECT_EQ(T.reorganize(-1, P.v4, P.u2, P.u2_to_v4), ReorganizeStatus::Unchanged);  // the junction's switch
  EXPECT_EQ(T.reorganize(P.v6, P.v4, P.u2, P.u2_to_v4), ReorganizeStatus::Unchanged);  // not on v4's chain
  for (int v = 0; v < T.size(); ++v) EXPECT_TRUE(same(T.vertex(v), before[v])) << v;
  EXPECT_THROW(T.reorganize(P.v2, P.v4, P.v1, P.u2_to_v4), ikswitch::InvalidInput);  // one tree
  EXPECT_THROW(T.reorganize(P.v2, P.v4, 1000, P.u2_to_v4), ikswitch::InvalidInput);
}

TEST(SearchTrees, RandomTreesKeepTheInvariantsThroughReorganisations) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  int moved_total = 0;
  for (int trial = 0; trial < 100; ++trial) {
    SearchTrees T;
    std::set<int> roots{T.addRoot(0, cfg(0, 0, 0, 0)), T.addRoot(1, cfg(5, 0, 3, 3)), T.addRoot(1, cfg(5, 2, 3, 4))};
    for (int k = 0; k < 40; ++k)
      grow(T, std::uniform_int_distribution<int>(0, T.size() - 1)(rng), u(rng), u(rng), u(rng) < -0.4,
           u(rng) < 0 ? 0 : 1);
    expectInvariants(T, roots);
    // Several failed switches in a row, as the planner meets them.
    for (int round = 0; round < 5; ++round) {
      const auto& m0 = T.members(0);
      const auto& m1 = T.members(1);
      const int s = m0[std::uniform_int_distribution<size_t>(0, m0.size() - 1)(rng)];
      const int g = m1[std::uniform_int_distribution<size_t>(0, m1.size() - 1)(rng)];
      // The connection, sometimes with a switch at the junction.
      CompositeConfig joint = T.vertex(g).c;
      const bool junction_switch = u(rng) < 0;
      if (junction_switch) joint.q[1][0] += 0.5;
      std::vector<PathPiece> s_to_g{transfer(T.vertex(s).c, joint)};
      if (junction_switch) s_to_g.push_back(ikswitch::switchPiece(joint, T.vertex(g).c, {1}));
      const auto path = T.pathThrough(s, g, s_to_g);
      int goal_root = g;
      while (T.vertex(goal_root).parent >= 0) goal_root = T.vertex(goal_root).parent;
      expectJoined(path, T.vertex(*roots.begin()).c, T.vertex(goal_root).c);
      std::vector<int> owners;
      for (const auto& m : path)
        if (m.is_switch) owners.push_back(m.owner);
      if (owners.empty()) continue;
      const int failed = owners[std::uniform_int_distribution<size_t>(0, owners.size() - 1)(rng)];
      if (failed < 0) {
        EXPECT_EQ(T.reorganize(failed, s, g, ikswitch::reversed(s_to_g)), ReorganizeStatus::Unchanged);
        continue;
      }
      // The vertices below the failed one (it included) move; nothing else changes.
      std::set<int> below{failed};
      for (bool grew = true; grew;) {
        grew = false;
        for (int v = 0; v < T.size(); ++v)
          if (!below.count(v) && below.count(T.vertex(v).parent)) {
            below.insert(v);
            grew = true;
          }
      }
      const int ft = T.vertex(failed).tree;
      const int x = ft == 0 ? s : g, y = ft == 0 ? g : s;
      const auto before = T.vertices();
      ASSERT_EQ(T.reorganize(failed, x, y, ft == 0 ? ikswitch::reversed(s_to_g) : s_to_g), ReorganizeStatus::Moved);
      expectInvariants(T, roots);
      for (int v = 0; v < T.size(); ++v) {
        if (below.count(v)) EXPECT_EQ(T.vertex(v).tree, 1 - ft);
        else EXPECT_TRUE(same(T.vertex(v), before[v]));
      }
      moved_total += static_cast<int>(below.size());
    }
  }
  EXPECT_GT(moved_total, 100);  // the trials did reorganise
}

// Trees grown by the planner on the L-shape while stage 2 keeps failing (a
// 1e-6 N grip holds nothing on an edge or a vertex, and one placement is tried
// per switch): the reorganised trees keep the invariants.
TEST(SearchTrees, PlannerGrownTreesKeepTheInvariants) {
  const test::LShape L;
  auto space = std::make_shared<ikswitch::CompositeStateSpace>(L.system, L.box);
  ompl::geometric::SimpleSetup ss(space);
  ss.getSpaceInformation()->setStateValidityChecker(
      std::make_shared<ikswitch::CompositeValidityChecker>(ss.getSpaceInformation()));
  ompl::base::ScopedState<> start(space);
  space->toState(L.start, start.get());
  ss.setStartState(start);
  ss.setGoal(std::make_shared<ikswitch::ObjectPoseGoal>(ss.getSpaceInformation(), L.goal));
  auto planner = std::make_shared<ikswitch::IKSwitchPlanner>(ss.getSpaceInformation());
  ikswitch::SwitchOptions weak;
  weak.max_grip_force = 1e-6;
  weak.placement_tries = 1;
  weak.candidates_per_try = 1;
  weak.placement.face = false;
  planner->setSwitchOptions(weak);
  planner->setMaxRegrasps(2);
  planner->setRange(0.3);
  ss.setPlanner(planner);
  ss.solve(2.0);
  const auto& st = planner->stats();
  EXPECT_GT(st.stage2_failures, 0);
  EXPECT_LE(st.reorganizations, st.stage2_failures);
  std::set<int> roots{0};
  for (int k = 1; k <= st.goal_configs; ++k) roots.insert(k);
  const SearchTrees& T = planner->trees();
  EXPECT_EQ(static_cast<std::size_t>(T.size()), st.start_tree + st.goal_tree);
  expectInvariants(T, roots);
  EXPECT_GT(st.reorganizations, 0);
}

// nearest() against a full sort by se3Distance of the object poses (rotated as well
// as moved) plus the switch penalty, over random trees, budgets, penalties and k.
TEST(SearchTrees, NearestMatchesAFullSort) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto pose = [&](double spread) {
    ikswitch::Pose T = ikswitch::Pose::Identity();
    T.translation() << spread * u(rng), spread * u(rng), spread * u(rng);
    T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    return T;
  };
  const double weight = 1.0 / M_PI;
  for (int trial = 0; trial < 20; ++trial) {
    SearchTrees T(weight);
    const double spread = trial % 2 ? 1.0 : 0.01;  // translation dominant, or rotation dominant
    CompositeConfig root = cfg(0, 0, 0, 0);
    root.object = pose(spread);
    T.addRoot(0, root);
    for (int v = 1; v < 300; ++v) {
      CompositeConfig c = cfg(0, 0, 0, 0);
      c.object = pose(spread);
      PathPiece edge;
      edge.is_switch = std::uniform_int_distribution<int>(0, 3)(rng) == 0;
      edge.configs = {T.vertex(v - 1).c, c};
      T.addVertex(std::uniform_int_distribution<int>(0, v - 1)(rng), c, {edge});
    }
    T.setSwitchPenalty(trial % 3 == 0 ? 0.0 : 0.05 * trial);
    for (int query = 0; query < 10; ++query) {
      const ikswitch::Pose target = pose(spread);
      const int budget = query % 4;
      std::vector<std::pair<double, int>> all;
      for (int id : T.members(0))
        if (T.vertex(id).switches <= budget)
          all.emplace_back(ikswitch::se3Distance(T.vertex(id).c.object, target, weight) +
                               T.switchPenalty() * T.vertex(id).switches,
                           id);
      std::sort(all.begin(), all.end());
      for (int k : {1, 2, 5}) {
        std::vector<int> expected;
        for (int i = 0; i < k && i < static_cast<int>(all.size()); ++i) expected.push_back(all[i].second);
        EXPECT_EQ(T.nearest(0, target, k, budget), expected) << "trial " << trial << " query " << query << " k " << k;
      }
    }
  }
}
