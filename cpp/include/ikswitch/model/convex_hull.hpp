// Convex hulls (Qhull) of point sets and of bodies' collision geometry: the
// placements of stage 2 (stage2/placement.hpp) and the convex mesh mode of the
// collision world (MeshCollision::Convex) use them.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "ikswitch/model/geometry.hpp"

namespace ikswitch {

/// A convex polytope in the object frame. Faces are maximal (coplanar
/// triangles merged) convex polygons, vertices counter-clockwise seen from
/// outside; `edges` are the polygon sides (i < j); every vertex is a corner.
struct ConvexHull {
  struct Face {
    std::vector<int> vertices;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward unit normal
  };
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::pair<int, int>> edges;
  std::vector<Face> faces;
};

/// Appends points whose convex hull holds the shape, in its body's frame (`local`
/// applied): a box's 8 corners, a mesh's vertices, a cylinder's circumscribed 16-gon
/// prism, a sphere's circumscribed geodesic polyhedron (42 points).
void appendShapePoints(const PlacedShape& s, std::vector<Eigen::Vector3d>& out);

/// Convex hull (Qhull) of a body's collision shapes, in its root frame. Boxes
/// give their 8 corners, meshes their vertices; a cylinder a 16-gon prism and a
/// sphere a geodesic polyhedron (a once-subdivided icosahedron, 42 points), both
/// circumscribed so that the hull contains the shape. Throws InvalidInput if the
/// body has no shape or its shapes are flat (no 3D hull).
ConvexHull computeConvexHull(const RigidBody& body);

/// Qhull hull of arbitrary points (same output conventions). Throws InvalidInput
/// on fewer than 4 points, non-finite points or a flat set.
ConvexHull computeConvexHull(const std::vector<Eigen::Vector3d>& points);

}  // namespace ikswitch
