#include "ikswitch/model/geometry.hpp"

#include <urdf_model/model.h>

#include <functional>

#include "ikswitch/core/error.hpp"
#include "model/urdf_loader.hpp"

namespace ikswitch {

double Shape::boundingRadius() const {
  switch (type) {
    case Type::Box: return 0.5 * size.norm();
    case Type::Cylinder: return std::hypot(size.x(), 0.5 * size.y());
    case Type::Sphere: return size.x();
  }
  return 0.0;
}

RigidBody RigidBody::fromUrdfFile(const std::string& path) {
  return fromUrdfString(detail::readFile(path, "URDF '" + path + "'"), "URDF '" + path + "'");
}

RigidBody RigidBody::fromUrdfString(const std::string& xml, const std::string& what) {
  auto model = detail::parseUrdf(xml, what);
  RigidBody body;
  body.name = model->getName();
  auto root = model->getRoot();
  if (!root) throw InvalidInput(what + ": the URDF has no root link");
  body.root_link = root->name;

  struct Mass { double m; Eigen::Vector3d c; Eigen::Matrix3d I; };  // I about c, root axes
  std::vector<Mass> masses;
  std::function<void(const urdf::Link&, const Pose&)> visit = [&](const urdf::Link& link, const Pose& X) {
    for (auto s : detail::linkCollisionShapes(link)) {
      s.local = X * s.local;
      body.shapes.push_back(s);
    }
    if (link.inertial && link.inertial->mass > 0) {
      const auto& in = *link.inertial;
      const Pose Xi = X * detail::toPose(in.origin);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      masses.push_back({in.mass, Xi.translation(), Xi.linear() * I * Xi.linear().transpose()});
    }
    for (const auto& child : link.child_links) {
      const auto& j = *child->parent_joint;
      if (j.type != urdf::Joint::FIXED)
        throw InvalidInput(what + ": joint '" + j.name + "' is movable; a rigid body may only have fixed joints");
      visit(*child, X * detail::toPose(j.parent_to_joint_origin_transform));
    }
  };
  visit(*root, Pose::Identity());

  for (const auto& m : masses) {
    body.mass += m.m;
    body.com += m.m * m.c;
  }
  if (body.mass > 0) {
    body.com /= body.mass;
    for (const auto& m : masses) {  // parallel-axis theorem
      const Eigen::Vector3d d = m.c - body.com;
      body.inertia += m.I + m.m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
  }
  return body;
}

}  // namespace ikswitch
