#include "model/urdf_loader.hpp"

#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "ikswitch/core/error.hpp"
#include "ikswitch/model/resource_resolver.hpp"
#include "model/mesh_loader.hpp"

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

std::vector<PlacedShape> ShapeReader::linkShapes(const urdf::Link& link) const {
  std::vector<PlacedShape> out;
  const std::string who = "link '" + link.name + "'";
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
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(*c->geometry);
        const Eigen::Vector3d scale(m.scale.x, m.scale.y, m.scale.z);
        const std::string path = resolveResource(m.filename, urdf_dir, options, who + ": mesh");
        ps.shape = Shape::fromMesh(loadMesh(path, scale, who), scale, mesh_collision);
        break;
      }
      default:
        throw InvalidInput(who + ": unknown collision geometry type");
    }
    if (ps.shape.type != Shape::Type::Mesh &&
        (!(ps.shape.size.array() >= 0).all() || !ps.shape.size.allFinite() || ps.shape.boundingRadius() <= 0))
      throw InvalidInput(who + ": collision shape with a zero, negative or NaN size");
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

/// Motion of a joint at position q (identity for floating and planar joints,
/// which have no single coordinate).
Pose jointMotion(const urdf::Joint& j, double q) {
  Pose M = Pose::Identity();
  const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (axis.norm() < 1e-12) return M;
  if (j.type == urdf::Joint::PRISMATIC)
    M.translation() = axis.normalized() * q;
  else if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS)
    M.linear() = Eigen::AngleAxisd(q, axis.normalized()).toRotationMatrix();
  return M;
}

/// Positions of the movable joints off the chain: given, mimicking, or 0 clamped into the limits.
class OffChainPositions {
 public:
  OffChainPositions(const urdf::ModelInterface& model, const std::map<std::string, bool>& chain_joints,
                    const std::map<std::string, double>& given, const std::string& what)
      : model_(model), chain_(chain_joints), given_(given), what_(what) {
    for (const auto& [name, v] : given) {
      auto j = model.getJoint(name);
      if (!j) throw InvalidInput(what + ": joint_positions names no joint of the URDF: '" + name + "'");
      if (chain_.count(name)) throw InvalidInput(what + ": joint_positions names '" + name + "', a joint of the arm's chain (those are the arm's joint vector)");
      if (!isMovable(*j)) throw InvalidInput(what + ": joint_positions names '" + name + "', which is not a movable joint");
      if (!std::isfinite(v)) throw InvalidInput(what + ": joint_positions['" + name + "'] is not finite");
      if (j->type != urdf::Joint::CONTINUOUS && j->limits && (v < j->limits->lower - 1e-12 || v > j->limits->upper + 1e-12))
        throw InvalidInput(what + ": joint_positions['" + name + "'] = " + std::to_string(v) + " is outside the joint's limits [" +
                           std::to_string(j->limits->lower) + ", " + std::to_string(j->limits->upper) + "]");
    }
  }
  double position(const urdf::Joint& j, int depth = 0) const {
    auto it = given_.find(j.name);
    if (it != given_.end()) {
      used_.insert(j.name);
      return it->second;
    }
    if (j.mimic && depth < 16) {
      auto master = model_.getJoint(j.mimic->joint_name);
      if (!master) throw InvalidInput(what_ + ": joint '" + j.name + "' mimics an unknown joint '" + j.mimic->joint_name + "'");
      if (chain_.count(master->name))
        throw InvalidInput(what_ + ": joint '" + j.name + "' off the chain mimics '" + master->name +
                           "' on the chain; such links cannot be placed at a fixed position (give the joint in joint_positions)");
      return j.mimic->multiplier * position(*master, depth + 1) + j.mimic->offset;
    }
    if (j.type == urdf::Joint::CONTINUOUS || !j.limits) return 0.0;
    return std::min(j.limits->upper, std::max(j.limits->lower, 0.0));
  }

 private:
  const urdf::ModelInterface& model_;
  const std::map<std::string, bool>& chain_;
  const std::map<std::string, double>& given_;
  std::string what_;
  mutable std::set<std::string> used_;

 public:
  /// Throws InvalidInput when a given position moved no link of the arm.
  void checkAllUsed() const {
    for (const auto& [name, v] : given_)
      if (!used_.count(name))
        throw InvalidInput(what_ + ": joint_positions names '" + name + "', which moves no link of the arm");
  }
};

// Attaches to `frame` every link that hangs on `link` off the chain: through
// fixed joints, and through movable joints at their off-chain positions.
void collectSubtree(const urdf::Link& link, int frame, const Pose& offset, const std::map<std::string, bool>& on_chain,
                    const ShapeReader& reader, const OffChainPositions& positions, std::vector<Arm::LinkShape>& shapes) {
  for (const auto& s : reader.linkShapes(link)) {
    PlacedShape p = s;
    p.local = offset * s.local;
    shapes.push_back({frame, p});
  }
  for (const auto& child : link.child_links) {
    const auto& j = *child->parent_joint;
    if (on_chain.count(child->name)) continue;
    Pose X = offset * toPose(j.parent_to_joint_origin_transform);
    if (j.type != urdf::Joint::FIXED) X = X * jointMotion(j, positions.position(j));
    collectSubtree(*child, frame, X, on_chain, reader, positions, shapes);
  }
}

}  // namespace

ChainDescription extractChain(const urdf::ModelInterface& model, const std::string& base, const std::string& tip,
                              const std::string& what, const ShapeReader& reader) {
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
  std::map<std::string, bool> chain_joints;
  for (const auto& j : path) {
    on_chain[j->child_link_name] = true;
    chain_joints[j->name] = true;
  }
  const OffChainPositions positions(model, chain_joints, reader.options.joint_positions, what);

  Pose acc = Pose::Identity();  // fixed transform accumulated since the last moving frame
  int frame = 0;
  collectSubtree(*base_link, 0, Pose::Identity(), on_chain, reader, positions, d.shapes);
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
    collectSubtree(*model.getLink(j->child_link_name), frame, acc, on_chain, reader, positions, d.shapes);
  }
  d.tip_offset = acc;
  positions.checkAllUsed();
  if (d.joints.empty()) throw InvalidInput(what + ": the chain from '" + base + "' to '" + tip + "' has no movable joint");
  return d;
}

}  // namespace ikswitch::detail
