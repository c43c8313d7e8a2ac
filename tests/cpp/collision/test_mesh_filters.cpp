// The collision world's culling and convex filters (bounding spheres, boxes,
// oriented boxes, hulls, convex pieces of non-convex meshes, the adaptive pair
// order, the separating planes a workspace keeps from one query to the next)
// against plain FCL: every checked pair of two-arm cells of mesh robots (UR5,
// Panda), tested pair by pair with FCL's BVH of the whole mesh (or, for meshes
// checked as convex hulls, FCL's convex of the hull) on random configurations
// and along random walks (small steps, as tracking makes them: the kept planes
// decide most pairs there), with and without the clearance. The world must
// report exactly the pairs plain FCL finds colliding (or closer than the
// clearance), and its first-hit answer must be whether there is any.
#include <gtest/gtest.h>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <ikswitch/collision/collision_world.hpp>
#include <ikswitch/model/convex_hull.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "../robot_models.hpp"
#include "../test_common.hpp"

using ikswitch::Pose;

namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

/// Plain FCL geometry: the whole mesh as one OBBRSS hierarchy (a mesh checked
/// as convex: its Qhull hull as FCL's convex), primitives as FCL's shapes.
Geometry plainGeometry(const ikswitch::Shape& s) {
  using T = ikswitch::Shape::Type;
  if (s.type == T::Box) return std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z());
  if (s.type == T::Cylinder) return std::make_shared<fcl::Cylinderd>(s.size.x(), s.size.y());
  if (s.type == T::Sphere) return std::make_shared<fcl::Sphered>(s.size.x());
  if (s.mesh_collision == ikswitch::MeshCollision::Convex) {
    const ikswitch::ConvexHull h = ikswitch::computeConvexHull(s.mesh->vertices);
    auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(h.vertices.begin(), h.vertices.end());
    auto faces = std::make_shared<std::vector<int>>();
    for (const auto& f : h.faces) {
      faces->push_back(static_cast<int>(f.vertices.size()));
      faces->insert(faces->end(), f.vertices.begin(), f.vertices.end());
    }
    return std::make_shared<fcl::Convexd>(vertices, static_cast<int>(h.faces.size()), faces);
  }
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> tris;
  for (const auto& t : s.mesh->triangles) tris.emplace_back(t[0], t[1], t[2]);
  model->beginModel(static_cast<int>(tris.size()), static_cast<int>(s.mesh->vertices.size()));
  model->addSubModel(s.mesh->vertices, tris);
  model->endModel();
  return model;
}

struct Placed {
  Geometry geometry;
  Pose pose;
};

struct MeshCell {
  std::vector<ikswitch::Arm> arms;
  ikswitch::RigidBody object;
  std::vector<std::pair<ikswitch::RigidBody, Pose>> env;
  std::map<const ikswitch::Shape*, Geometry> cache;

  Geometry geometry(const ikswitch::Shape& s) {
    auto& g = cache[&s];
    if (!g) g = plainGeometry(s);
    return g;
  }

  /// Every body by its world name, placed for configuration q and object pose.
  std::map<std::string, Placed> bodies(const std::vector<Eigen::VectorXd>& q, const Pose& object_pose,
                                       const std::vector<std::string>& names) {
    std::map<std::string, Placed> out;
    for (size_t i = 0; i < arms.size(); ++i) {
      std::vector<Pose> frames;
      arms[i].framePoses(q[i], frames);
      for (const auto& ls : arms[i].linkShapes())
        out[names[i] + "/" + ls.placed.name] = {geometry(ls.placed.shape), frames[ls.frame] * ls.placed.local};
    }
    for (const auto& s : object.shapes) out["object/" + s.name] = {geometry(s.shape), object_pose * s.local};
    for (const auto& [body, pose] : env)
      for (const auto& s : body.shapes) out["env/" + s.name] = {geometry(s.shape), pose * s.local};
    return out;
  }
};

/// Whether plain FCL finds the two bodies colliding, or closer than m.
bool plainCollides(const Placed& a, const Placed& b, double m) {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  if (fcl::collide(a.geometry.get(), a.pose, b.geometry.get(), b.pose, request, result) > 0) return true;
  if (m <= 0) return false;
  fcl::DistanceRequestd dreq;
  fcl::DistanceResultd dres;
  fcl::distance(a.geometry.get(), a.pose, b.geometry.get(), b.pose, dreq, dres);
  return dres.min_distance < m;
}

struct Tally {
  int configurations = 0, colliding_configurations = 0, colliding_pairs = 0, mismatches = 0;
};

/// The next configuration of arm `arm`: uniform in its limits, or (a walk) a step
/// of at most `step` rad per joint from `q`, within the limits.
Eigen::VectorXd nextQ(const ikswitch::Arm& arm, const Eigen::VectorXd& q, double step, std::mt19937& rng) {
  if (step <= 0 || q.size() == 0) return robots::randomQ(arm, rng);
  Eigen::VectorXd next = q;
  for (int i = 0; i < arm.dof(); ++i)
    next[i] = std::clamp(q[i] + std::uniform_real_distribution<double>(-step, step)(rng), arm.lower()[i], arm.upper()[i]);
  return next;
}

/// `n` configurations of the cell (arms uniform in their limits, or with `step`
/// random walks of 40 steps from collision-free such, so that walks run into
/// collisions and out of them; the object 5 cm beyond the first arm's tip, held
/// by it), world against plain FCL.
Tally compare(MeshCell& cell, const std::vector<std::string>& grasp_links, double clearance, int n, unsigned seed,
              double step = 0.0) {
  ikswitch::CollisionWorldOptions options;
  options.arm_names = {"left", "right"};
  options.grasp_links = grasp_links;
  options.clearance = clearance;
  const ikswitch::CollisionWorld world(cell.arms, cell.object, cell.env, options);
  ikswitch::CollisionQuery query;
  query.holding = {true, false};
  ikswitch::CollisionWorkspace ws(world), first_hit_ws(world), start_ws(world);
  std::mt19937 rng(seed);
  Tally t;
  std::vector<Eigen::VectorXd> q(2);
  auto objectPose = [&] { return cell.arms[0].fk(q[0]) * test::translation(0, 0, 0.05); };
  for (int k = 0; k < n; ++k) {
    const bool walk_start = step > 0 && k % 40 == 0;
    for (int tries = 0; tries < (walk_start ? 1000 : 1); ++tries) {
      for (int i = 0; i < 2; ++i) q[i] = nextQ(cell.arms[i], q[i], k % 40 == 0 ? 0.0 : step, rng);
      const Pose start_pose = objectPose();
      if (!walk_start || !world.inCollision(start_ws, q, &start_pose, query)) break;
    }
    const Pose object_pose = objectPose();
    const auto placed = cell.bodies(q, object_pose, options.arm_names);
    std::set<std::pair<std::string, std::string>> expected, reported;
    for (const auto& p : world.checkedPairs(query)) {
      const auto ia = placed.find(p.a), ib = placed.find(p.b);
      EXPECT_TRUE(ia != placed.end() && ib != placed.end()) << p.a << " - " << p.b;
      if (ia == placed.end() || ib == placed.end()) continue;
      const double m = p.kind == ikswitch::PairKind::Self ? 0.0 : clearance;  // the world's rule
      if (plainCollides(ia->second, ib->second, m)) expected.insert({p.a, p.b});
    }
    std::vector<ikswitch::CollisionPairInfo> contacts;
    world.inCollision(ws, q, &object_pose, query, &contacts);
    for (const auto& c : contacts) reported.insert({c.a, c.b});
    for (const auto& e : expected)
      if (!reported.count(e)) ++t.mismatches, ADD_FAILURE() << "missed: " << e.first << " - " << e.second;
    for (const auto& r : reported)
      if (!expected.count(r)) ++t.mismatches, ADD_FAILURE() << "not in plain FCL: " << r.first << " - " << r.second;
    EXPECT_EQ(world.inCollision(first_hit_ws, q, &object_pose, query), !expected.empty());
    ++t.configurations;
    t.colliding_configurations += expected.empty() ? 0 : 1;
    t.colliding_pairs += static_cast<int>(expected.size());
  }
  return t;
}

MeshCell cell(const ikswitch::Arm& arm) {
  MeshCell c;
  for (double y : {-0.536, 0.536}) c.arms.push_back(arm.withBasePose(test::translation(0, y, 0)));
  c.object = ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf"));
  c.env.emplace_back(ikswitch::RigidBody::fromUrdfFile(test::urdf("workcell.urdf")), Pose::Identity());
  return c;
}

void expectSameAsPlainFcl(MeshCell& c, const std::vector<std::string>& grasp_links, double step = 0.0) {
  for (double clearance : {0.0, 0.003}) {
    const Tally t = compare(c, grasp_links, clearance, clearance > 0 ? 100 : 250, 97, step);
    EXPECT_EQ(t.mismatches, 0) << "clearance " << clearance;
    // Both answers occur, and many pairs collide: the comparison is not vacuous
    // (walks start collision free, and fewer of their configurations collide).
    const int share = step > 0 ? 20 : 10;
    EXPECT_GT(t.colliding_configurations, t.configurations / share) << "clearance " << clearance;
    EXPECT_LT(t.colliding_configurations, t.configurations) << "clearance " << clearance;
    EXPECT_GT(t.colliding_pairs, t.configurations / (step > 0 ? share : 2)) << "clearance " << clearance;
  }
}

}  // namespace

TEST(MeshFilters, Ur5CellAgreesWithPlainFclPairByPair) {
  REQUIRE_ROBOT_DATA();
  MeshCell c = cell(robots::ur("ur5"));
  expectSameAsPlainFcl(c, {"wrist_3_link"});
}

// Steps of up to 0.05 rad per joint, a few tracking steps': the planes kept from the last
// query decide most pairs, and must never decide one FCL decides otherwise.
TEST(MeshFilters, Ur5CellAgreesWithPlainFclAlongWalks) {
  REQUIRE_ROBOT_DATA();
  MeshCell c = cell(robots::ur("ur5"));
  expectSameAsPlainFcl(c, {"wrist_3_link"}, 0.05);
}

TEST(MeshFilters, ConvexUr5CellAgreesWithPlainFclAlongWalks) {
  REQUIRE_ROBOT_DATA();
  MeshCell c = cell(robots::ur("ur5").withMeshCollision(ikswitch::MeshCollision::Convex));
  expectSameAsPlainFcl(c, {"wrist_3_link"}, 0.05);
  expectSameAsPlainFcl(c, {"wrist_3_link"});
}

TEST(MeshFilters, PandaCellAgreesWithPlainFclAlongWalks) {
  REQUIRE_ROBOT_DATA();
  MeshCell c = cell(robots::panda());
  expectSameAsPlainFcl(c, {"panda_hand", "panda_leftfinger", "panda_rightfinger"}, 0.05);
}

TEST(MeshFilters, PandaCellAgreesWithPlainFclPairByPair) {
  REQUIRE_ROBOT_DATA();
  MeshCell c = cell(robots::panda());
  expectSameAsPlainFcl(c, {"panda_hand", "panda_leftfinger", "panda_rightfinger"});
}
