#include "model/urdf_loader.hpp"

#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "ikswitch/core/error.hpp"

namespace ikswitch::detail {

std::string readFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(what + ": cannot read file '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

urdf::ModelInterfaceSharedPtr parseUrdf(const std::string& xml, const std::string& what) {
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InvalidInput(what + ": the URDF is empty");
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    throw InvalidInput(what + ": malformed URDF (" + e.what() + ")");
  }
  if (!model) throw InvalidInput(what + ": malformed URDF (the parser rejected it)");
  return model;
}

Pose toPose(const urdf::Pose& p) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

std::vector<PlacedShape> linkCollisionShapes(const urdf::Link& link) {
  std::vector<PlacedShape> out;
  for (const auto& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    PlacedShape ps;
    ps.link = link.name;
    ps.name = c->name.empty() ? link.name : c->name;
    ps.local = toPose(c->origin);
    switch (c->geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*c->geometry);
        ps.shape = Shape::box(b.dim.x, b.dim.y, b.dim.z);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cy = static_cast<const urdf::Cylinder&>(*c->geometry);
        ps.shape = Shape::cylinder(cy.radius, cy.length);
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(*c->geometry);
        ps.shape = Shape::sphere(s.radius);
        break;
      }
      default:
        throw InvalidInput("link '" + link.name +
                           "': mesh collision geometry is not supported; use boxes, cylinders or spheres");
    }
    if (!(ps.shape.size.array() >= 0).all() || !ps.shape.size.allFinite() || ps.shape.boundingRadius() <= 0)
      throw InvalidInput("link '" + link.name + "': collision shape with a zero, negative or NaN size");
    out.push_back(ps);
  }
  return out;
}

namespace {

bool isMovable(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS || j.type == urdf::Joint::PRISMATIC;
}

std::string linkList(const urdf::ModelInterface& model) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  std::string s;
  for (size_t i = 0; i < links.size() && i < 40; ++i) s += (i ? ", " : "") + links[i]->name;
  if (links.size() > 40) s += ", ...";
  return s;
}

urdf::LinkConstSharedPtr requireLink(const urdf::ModelInterface& model, const std::string& name,
                                     const std::string& role, const std::string& what) {
  auto link = model.getLink(name);
  if (!link)
    throw InvalidInput(what + ": no " + role + " link named '" + name + "' (links: " + linkList(model) + ")");
  return link;
}

// Attaches every link that hangs on `link` through fixed joints alone to `frame`.
void collectFixedSubtree(const urdf::Link& link, int frame, const Pose& offset,
                         const std::map<std::string, bool>& on_chain, std::vector<Arm::LinkShape>& shapes) {
  for (const auto& s : linkCollisionShapes(link)) {
    PlacedShape p = s;
    p.local = offset * s.local;
    shapes.push_back({frame, p});
  }
  for (const auto& child : link.child_links) {
    const auto& j = *child->parent_joint;
    if (j.type != urdf::Joint::FIXED || on_chain.count(child->name)) continue;
    collectFixedSubtree(*child, frame, offset * toPose(j.parent_to_joint_origin_transform), on_chain, shapes);
  }
}

}  // namespace

ChainDescription extractChain(const urdf::ModelInterface& model, const std::string& base, const std::string& tip,
                              const std::string& what) {
  auto base_link = requireLink(model, base, "base", what);
  auto tip_link = requireLink(model, tip, "tip", what);

  // Walk up from the tip to the base.
  std::vector<urdf::JointConstSharedPtr> path;  // base-to-tip order once reversed
  for (auto l = tip_link; l->name != base;) {
    auto parent = l->getParent();
    if (!parent || !l->parent_joint)
      throw InvalidInput(what + ": link '" + base + "' is not an ancestor of link '" + tip + "'");
    path.push_back(l->parent_joint);
    l = parent;
  }
  std::reverse(path.begin(), path.end());

  ChainDescription d;
  d.robot_name = model.getName();
  std::map<std::string, bool> on_chain{{base, true}};
  for (const auto& j : path) on_chain[j->child_link_name] = true;

  Pose acc = Pose::Identity();  // fixed transform accumulated since the last moving frame
  int frame = 0;
  collectFixedSubtree(*base_link, 0, Pose::Identity(), on_chain, d.shapes);
  for (const auto& j : path) {
    acc = acc * toPose(j->parent_to_joint_origin_transform);
    if (isMovable(*j)) {
      ArmJoint aj;
      aj.name = j->name;
      aj.origin = acc;
      Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
      if (!axis.allFinite() || axis.norm() < 1e-9) throw InvalidInput(what + ": joint '" + j->name + "' has a zero axis");
      aj.axis = axis.normalized();
      aj.prismatic = j->type == urdf::Joint::PRISMATIC;
      double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
      double vel = std::numeric_limits<double>::infinity();
      if (j->limits) {
        if (j->type != urdf::Joint::CONTINUOUS) {
          lo = j->limits->lower;
          hi = j->limits->upper;
        }
        if (j->limits->velocity > 0) vel = j->limits->velocity;
      } else if (j->type != urdf::Joint::CONTINUOUS) {
        throw InvalidInput(what + ": joint '" + j->name + "' has no <limit>");
      }
      if (!(lo <= hi)) throw InvalidInput(what + ": joint '" + j->name + "' has lower limit above upper limit");
      d.joints.push_back(aj);
      d.lower.push_back(lo);
      d.upper.push_back(hi);
      d.velocity.push_back(vel);
      acc = Pose::Identity();
      ++frame;
    } else if (j->type != urdf::Joint::FIXED) {
      throw InvalidInput(what + ": joint '" + j->name + "' on the chain is neither revolute, continuous, prismatic nor fixed");
    }
    collectFixedSubtree(*model.getLink(j->child_link_name), frame, acc, on_chain, d.shapes);
  }
  d.tip_offset = acc;
  if (d.joints.empty()) throw InvalidInput(what + ": the chain from '" + base + "' to '" + tip + "' has no movable joint");
  return d;
}

}  // namespace ikswitch::detail
