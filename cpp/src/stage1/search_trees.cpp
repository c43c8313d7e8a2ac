#include "ikswitch/stage1/search_trees.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

SearchTrees::SearchTrees(double rotation_weight) : rotation_weight_(rotation_weight) {}

void SearchTrees::clear() {
  vertices_.clear();
  members_[0].clear();
  members_[1].clear();
}

int SearchTrees::addRoot(int tree, const CompositeConfig& c) {
  if (tree != 0 && tree != 1) throw InvalidInput("search trees: tree must be 0 (start) or 1 (goal)");
  TreeVertex v;
  v.c = c;
  v.tree = tree;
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
  vertices_.push_back(std::move(v));
  members_[vertices_.back().tree].push_back(size() - 1);
  return size() - 1;
}

std::vector<int> SearchTrees::nearest(int tree, const Pose& T, int k, int budget) const {
  std::vector<std::pair<double, int>> d;
  for (int id : members_[tree]) {
    const TreeVertex& v = vertices_[id];
    if (v.switches <= budget)
      d.emplace_back(se3Distance(v.c.object, T, rotation_weight_) + switch_penalty_ * v.switches, id);
  }
  const size_t n = std::min<size_t>(std::max(k, 0), d.size());
  std::partial_sort(d.begin(), d.begin() + n, d.end());
  std::vector<int> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(d[i].second);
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
