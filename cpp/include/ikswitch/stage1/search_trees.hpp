// The two search trees of the IK-switch planner (Xian et al., RA-L 2017,
// section IV-A, Algorithm 1: the forward and backward trees of a BiRRT in
// composite configurations, grown in object SE(3) space), with the
// reorganisation that keeps a subtree after a failed IK switch (section IV-C,
// "Handling Failures in IK-Switch Planning").
//
// A vertex holds a composite configuration and the edge from its parent: path
// pieces (closed-chain transfers and IK switches) from the parent's
// configuration to its own. Edges run away from the root in both trees (in the
// goal tree, against the direction of the final path). A vertex's switch count
// is the number of IK switches on the chain from its root (the paper's
// RegraspCount); nearest neighbours are restricted by it.
//
// The structure stands alone (no planner, no state space): it is tested on
// constructed trees.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "ikswitch/stage1/global_path.hpp"

namespace ikswitch {

struct TreeVertex {
  CompositeConfig c;  ///< the configuration the vertex grows from (after its edge's IK switch, if any)
  int parent = -1;    ///< -1: a root
  int tree = 0;       ///< 0: the start tree, 1: the goal tree
  int switches = 0;   ///< IK switches on the chain from the root to the vertex
  std::vector<PathPiece> edge;  ///< from the parent's c to c (empty for a root)
};

/// What SearchTrees::reorganize did.
enum class ReorganizeStatus {
  Moved,      ///< the failed vertex's subtree joined the other tree
  Unchanged,  ///< nothing to move: the failed vertex is not on the connection's side
};

class SearchTrees {
 public:
  /// `rotation_weight`: c of the SE(3) distance of the nearest-neighbour queries.
  explicit SearchTrees(double rotation_weight = 1.0 / 3.14159265358979323846);

  /// Removes every vertex.
  void clear();
  /// A root of `tree` (0 start, 1 goal) at `c`; returns its id (ids are 0, 1, ...
  /// in the order vertices are added).
  int addRoot(int tree, const CompositeConfig& c);
  /// A vertex at `c` below `parent`, in its tree, reached through `edge` (pieces
  /// from parent's configuration to `c`); its switch count is the parent's plus
  /// the switches of `edge`. Returns its id.
  int addVertex(int parent, const CompositeConfig& c, std::vector<PathPiece> edge);

  int size() const { return static_cast<int>(vertices_.size()); }
  const TreeVertex& vertex(int id) const { return vertices_[id]; }
  const std::vector<TreeVertex>& vertices() const { return vertices_; }
  /// The ids of the vertices of `tree`, in increasing order.
  const std::vector<int>& members(int tree) const { return members_[tree]; }

  /// Nearest-neighbour bias: each IK switch of a vertex adds this much to its
  /// distance (0: the paper's plain distance).
  void setSwitchPenalty(double penalty) { switch_penalty_ = penalty; }
  double switchPenalty() const { return switch_penalty_; }

  /// The `k` vertices of `tree` nearest to the object pose `T` (SE(3) distance of
  /// their object poses plus the switch penalty) among those with at most
  /// `budget` IK switches, nearest first (ties: the lower id first).
  std::vector<int> nearest(int tree, const Pose& T, int k, int budget) const;

  /// The pieces from the root of v's tree to v's configuration; each IK switch
  /// names the vertex whose edge holds it (PathPiece::owner).
  std::vector<PathPiece> chain(int v) const;

  /// The pieces of the path from the root of start-tree vertex `s` to the root
  /// of goal-tree vertex `g` through their connection, `s_to_g` the pieces from
  /// s's configuration to g's: chain(s), `s_to_g`, then chain(g) reversed.
  std::vector<PathPiece> pathThrough(int s, int g, const std::vector<PathPiece>& s_to_g) const;

  /// Reorganisation after the IK switch on the edge of vertex `failed` could not
  /// be planned (section IV-C). The trees were connected through `x` (in
  /// failed's tree) and `y` (in the other); `y_to_x` are the pieces from y's
  /// configuration to x's. Only the edge from failed's parent to `failed` is
  /// dropped and the connection is kept: the chain x, parent(x), ..., failed is
  /// turned around (each edge reversed), x hangs from y through `y_to_x`, and
  /// every vertex below x joins y's tree with its switch count updated.
  /// Unchanged if `failed` is not on x's root chain (or is -1). Throws
  /// InvalidInput if x or y is not a vertex or both are in one tree.
  ReorganizeStatus reorganize(int failed, int x, int y, std::vector<PathPiece> y_to_x);

 private:
  std::vector<TreeVertex> vertices_;
  std::vector<Eigen::Quaterniond> rotations_;  ///< per vertex: its object orientation (for nearest)
  std::vector<int> members_[2];
  double rotation_weight_;
  double switch_penalty_ = 0.0;
};

}  // namespace ikswitch
