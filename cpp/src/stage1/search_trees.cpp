#include "ikswitch/stage1/search_trees.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

SearchTrees::SearchTrees(double rotation_weight) : rotation_weight_(rotation_weight) {}

void SearchTrees::clear() {
  vertices_.clear();
  rotations_.clear();
  members_[0].clear();
  members_[1].clear();
}

int SearchTrees::addRoot(int tree, const CompositeConfig& c) {
  if (tree != 0 && tree != 1) throw InvalidInput("search trees: tree must be 0 (start) or 1 (goal)");
  TreeVertex v;
  v.c = c;
  v.tree = tree;
  rotations_.emplace_back(c.object.linear());
  vertices_.push_back(std::move(v));
  members_[tree].push_back(size() - 1);
  return size() - 1;
}

int SearchTrees::addVertex(int parent, const CompositeConfig& c, std::vector<PathPiece> edge) {
  if (parent < 0 || parent >= size()) throw InvalidInput("search trees: no parent vertex " + std::to_string(parent));
  TreeVertex v;
  v.c = c;
  v.parent = parent;
  v.tree = vertices_[parent].tree;
  v.switches = vertices_[parent].switches + countSwitches(edge);
  v.edge = std::move(edge);
  rotations_.emplace_back(c.object.linear());
  vertices_.push_back(std::move(v));
  members_[vertices_.back().tree].push_back(size() - 1);
  return size() - 1;
}

std::vector<int> SearchTrees::nearest(int tree, const Pose& T, int k, int budget) const {
  // A linear scan keeping the k best (distance, id) pairs in a max-heap: a tree of
  // some thousand vertices needs no spatial index, but its distances must be cheap.
  // The vertices' orientations are kept as quaternions: the angle between two is
  // 2 atan2(|v|, |w|) of their relative quaternion (as Eigen's AngleAxis computes
  // it), whose |w| is the quaternions' |dot product|. Two lower bounds skip most
  // vertices before their atan2: the translation alone, and the angle alone (|dot|
  // below cos(theta_max / 2), theta_max the angle that alone makes the k-th best
  // distance). Both skip only vertices strictly beyond the k-th best, so that ties
  // resolve by id as a full sort would.
  const size_t n = static_cast<size_t>(std::max(k, 0));
  if (n == 0) return {};
  const Eigen::Quaterniond qt(T.linear());
  std::vector<std::pair<double, int>> best;
  best.reserve(n + 1);
  double min_dot = -1.0;  // |dot| below this: beyond the k-th best by the angle alone
  for (int id : members_[tree]) {
    const TreeVertex& v = vertices_[id];
    if (v.switches > budget) continue;
    const double penalty = switch_penalty_ * v.switches;
    const double dt2 = (v.c.object.translation() - T.translation()).squaredNorm();
    const double dot = std::abs(rotations_[id].dot(qt));
    if (best.size() == n && (std::sqrt(dt2) + penalty > best.front().first || dot < min_dot)) continue;
    const Eigen::Quaterniond r = rotations_[id].conjugate() * qt;
    const double th = 2.0 * std::atan2(r.vec().norm(), std::abs(r.w()));
    best.emplace_back(std::sqrt(rotation_weight_ * th * th + dt2) + penalty, id);
    std::push_heap(best.begin(), best.end());
    if (best.size() > n) {
      std::pop_heap(best.begin(), best.end());
      best.pop_back();
    }
    if (best.size() == n && rotation_weight_ > 0) {
      const double theta_max = best.front().first / std::sqrt(rotation_weight_);
      // with a margin far above the rounding of dot and of the angle
      min_dot = theta_max >= M_PI ? -1.0 : std::cos(0.5 * theta_max) - 1e-9;
    }
  }
  std::sort_heap(best.begin(), best.end());
  std::vector<int> out;
  out.reserve(best.size());
  for (const auto& e : best) out.push_back(e.second);
  return out;
}

std::vector<PathPiece> SearchTrees::chain(int v) const {
  std::vector<int> ids;
  for (int w = v; w >= 0; w = vertices_[w].parent) ids.push_back(w);
  std::vector<PathPiece> pieces;
  for (auto it = ids.rbegin(); it != ids.rend(); ++it)
    for (PathPiece m : vertices_[*it].edge) {
      if (m.is_switch) m.owner = *it;
      pieces.push_back(std::move(m));
    }
  return pieces;
}

std::vector<PathPiece> SearchTrees::pathThrough(int s, int g, const std::vector<PathPiece>& s_to_g) const {
  std::vector<PathPiece> pieces = chain(s);
  pieces.insert(pieces.end(), s_to_g.begin(), s_to_g.end());
  for (auto& m : reversed(chain(g))) pieces.push_back(std::move(m));
  return pieces;
}

ReorganizeStatus SearchTrees::reorganize(int failed, int x, int y, std::vector<PathPiece> y_to_x) {
  if (x < 0 || x >= size() || y < 0 || y >= size() || vertices_[x].tree == vertices_[y].tree)
    throw InvalidInput("search trees: reorganize needs a connection between the two trees");
  if (failed < 0) return ReorganizeStatus::Unchanged;
  std::vector<int> line;  // x, parent(x), ..., failed
  for (int w = x; w >= 0; w = vertices_[w].parent) {
    line.push_back(w);
    if (w == failed) break;
  }
  if (line.back() != failed) return ReorganizeStatus::Unchanged;
  // Turn the chain around: line[k] hangs from line[k - 1] through the reversed
  // edge that led from line[k] to line[k - 1]; failed's own edge is dropped.
  std::vector<std::vector<PathPiece>> old;
  for (int w : line) old.push_back(std::move(vertices_[w].edge));
  vertices_[x].parent = y;
  vertices_[x].edge = std::move(y_to_x);
  for (size_t k = 1; k < line.size(); ++k) {
    vertices_[line[k]].parent = line[k - 1];
    vertices_[line[k]].edge = reversed(old[k - 1]);
  }
  // Every vertex below x (x's new subtree: all of failed's old subtree) joins
  // y's tree; switch counts are recomputed parents first.
  std::vector<std::vector<int>> children(vertices_.size());
  for (int w = 0; w < size(); ++w)
    if (vertices_[w].parent >= 0) children[vertices_[w].parent].push_back(w);
  const int tree = vertices_[y].tree;
  std::vector<int> order{x};
  for (size_t k = 0; k < order.size(); ++k) {
    TreeVertex& v = vertices_[order[k]];
    v.tree = tree;
    v.switches = vertices_[v.parent].switches + countSwitches(v.edge);
    order.insert(order.end(), children[order[k]].begin(), children[order[k]].end());
  }
  for (auto& m : members_) m.clear();
  for (int w = 0; w < size(); ++w) members_[vertices_[w].tree].push_back(w);
  return ReorganizeStatus::Moved;
}

}  // namespace ikswitch
