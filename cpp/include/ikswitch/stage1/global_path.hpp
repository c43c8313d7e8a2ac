// The global path of stage 1 (Xian et al., RA-L 2017, section IV-A, Algorithm 1:
// GeneratePath): closed-chain transfers separated by IK-switch requests, from
// the start to the goal. It is assembled from path pieces, the transfers and IK
// switches that the planner's tree edges are made of (search_trees.hpp).
#pragma once

#include <vector>

#include "ikswitch/stage1/closed_chain_path.hpp"

namespace ikswitch {

/// A stage-1 global path: `transfers[k]` are closed-chain waypoints (the first
/// is the configuration the transfer starts from), `switches[k]` the IK switch
/// between `transfers[k]` and `transfers[k + 1]`.
struct GlobalPath {
  std::vector<std::vector<CompositeConfig>> transfers;
  std::vector<std::vector<double>> times;  ///< per transfer: seconds from its start (first = 0)
  std::vector<SwitchRequest> switches;
  bool empty() const { return transfers.empty(); }
};

/// One piece of a path: a closed-chain transfer, or an IK switch at a fixed object pose.
struct PathPiece {
  bool is_switch = false;
  /// Transfer: the waypoints, the first where it starts. IK switch: {before, after}.
  std::vector<CompositeConfig> configs;
  std::vector<double> times;  ///< transfer only: seconds from its start, first = 0
  std::vector<int> arms;      ///< IK switch only: the arms that switch
  /// IK switch only, in a path read off the trees (SearchTrees::chain): the vertex
  /// whose edge holds it; -1 for a switch at a tree junction (not on any edge).
  int owner = -1;
};

/// A transfer from `from` through `waypoints` (at `times`, seconds from `from`).
PathPiece transferPiece(const CompositeConfig& from, const std::vector<CompositeConfig>& waypoints,
                        const std::vector<double>& times);
/// An IK switch of `arms` from `before` to `after` (the same object pose).
PathPiece switchPiece(const CompositeConfig& before, const CompositeConfig& after, const std::vector<int>& arms);

/// The piece run backwards (a transfer's times become T - t, reversed).
PathPiece reversed(const PathPiece& p);
/// The pieces run backwards: last piece first, each reversed.
std::vector<PathPiece> reversed(const std::vector<PathPiece>& pieces);
/// Number of IK switches among the pieces.
int countSwitches(const std::vector<PathPiece>& pieces);

/// The arms whose joint vectors differ by more than `tol` (max norm) between `a`
/// and `b`: the arms that an IK switch from `a` to `b` moves.
std::vector<int> differingArms(const CompositeConfig& a, const CompositeConfig& b, double tol);

/// Joins pieces, the first starting at `start`, into a GlobalPath: consecutive
/// transfers merge (times continue), an IK switch with no transfer before or
/// after it gets a one-configuration transfer.
GlobalPath assembleGlobalPath(const std::vector<PathPiece>& pieces, const CompositeConfig& start);

}  // namespace ikswitch
