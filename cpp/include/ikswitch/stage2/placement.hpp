// Placement configurations of the object on support surfaces: the paper's
// SamplePlacementConfig (Xian et al., RA-L 2017, section IV-B). Given an
// object pose, the object is rotated a little so that a feature of its convex
// hull (a vertex, an edge or a face) touches a support surface alone, then
// translated along the surface normal until it touches, and copies translated
// by small random perturbations parallel to the surface are returned. Each
// candidate lists its contact points (the feature's vertices), ready for
// checkStaticEquilibrium (static_equilibrium.hpp); checking reachability and
// equilibrium is the caller's job.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "ikswitch/model/closed_chain_system.hpp"
#include "ikswitch/model/convex_hull.hpp"
#include "ikswitch/model/geometry.hpp"
#include "ikswitch/core/pose_utils.hpp"
#include "ikswitch/stage2/static_equilibrium.hpp"

namespace ikswitch {

struct Placement {
  enum class Contact { Vertex, Edge, Face };
  Pose pose = Pose::Identity();          ///< object pose (world)
  Contact type = Contact::Face;
  std::vector<SupportContact> contacts;  ///< the feature's vertices, surface normal and friction
  int support = -1;                      ///< index of the support surface
  int feature = -1;                      ///< index of the hull vertex / edge / face that touches
  double rotation = 0.0;                 ///< angle of the rotation applied to the input pose (rad)
};

struct PlacementOptions {
  int lateral_samples = 4;            ///< copies per feature; the first is not perturbed
  int features_per_type = 3;          ///< features per contact type, least rotation first (paper: 1)
  double lateral_perturbation = 0.03; ///< m, radius of the disc of lateral perturbations
  bool vertex = true, edge = true, face = true;
  double max_rotation = M_PI / 3;     ///< rad, do not tilt more than this to make a feature touch
  double max_drop = 0.5;              ///< m, the object's lowest point must be within this above the surface
  /// rad: an edge or vertex placement keeps the downward direction at least this
  /// far inside the feature's normal cone, so that the other hull vertices clear
  /// the surface (by about this angle times their distance to the feature).
  double feature_margin = 0.05;
};

/// Placement candidates near `object_pose` (world) on every support surface
/// below the object: its lowest hull point at most `max_drop` above the surface
/// plane and not below it (1e-6 tolerance), and its projection within the
/// surface extents grown by `lateral_perturbation`. Per surface, for each
/// enabled contact type in the order Face, Edge, Vertex: the feature needing
/// the least rotation (the one lowest along the surface normal; the paper's
/// choice) and then the next `features_per_type - 1` by rotation are chosen.
/// More than one feature per type, because the paper's retries perturb the pose
/// too little to change the feature (0.15 rad), so a request whose least-rotation
/// features fail (a gripper meets the support: every placement on a face puts the
/// fingers at the same height above it) failed in every retry, and stage 1 had to
/// grow elsewhere. Measured over 50 seeds not used to choose it (100-149): the
/// L-shape's failed requests 0.56 to 0.28 per run, the chair's 4.1 to 2.8, at 3
/// features and 9 candidates per try against 1 and 6;
///  - Face: the face whose outward normal is closest to -n is turned to -n;
///  - Edge: the object is turned the least so that the edge is parallel to the
///    surface and the downward direction lies inside the arc of the normals of
///    its two faces (by feature_margin), so the edge alone touches;
///  - Vertex: the lowest vertex; if it does not touch alone (by
///    feature_margin), the object is turned a little towards the vertex's
///    normal-cone centre;
/// the rotation is about the feature's centre and at most max_rotation; the
/// object is then translated along -n until the feature lies on the plane (the
/// rest of the hull above it). `lateral_samples` copies follow, translated
/// parallel to the plane by a uniform sample of the disc of radius
/// `lateral_perturbation` (the first copy unperturbed); those whose contact
/// points all lie inside the surface extents are returned. Contact normals are
/// the surface normal (into the object), friction the surface's.
/// Throws InvalidInput on a malformed hull (indices out of range, an edge not
/// shared by two faces), a pose that is not a rigid transform, or bad options.
std::vector<Placement> placementCandidates(const ConvexHull& hull, const Pose& object_pose,
                                           const std::vector<SupportSurface>& supports, std::mt19937_64& rng,
                                           const PlacementOptions& options = {});

}  // namespace ikswitch
