#include "ikswitch/timing/post_processing.hpp"

#include <iterator>

#include "ikswitch/stage1/global_path.hpp"

namespace ikswitch {

namespace {

// Summed joint-space length (all arms) of cs[i..j].
double jointLength(const std::vector<CompositeConfig>& cs, size_t i, size_t j) {
  double L = 0;
  for (size_t k = i + 1; k <= j; ++k)
    for (size_t a = 0; a < cs[k].q.size(); ++a) L += (cs[k].q[a] - cs[k - 1].q[a]).norm();
  return L;
}

// Summed joint-space length of `from` followed by `path`: the same sums, in the same
// order, as jointLength of the path {from, path...}, without building it.
double jointLength(const CompositeConfig& from, const std::vector<CompositeConfig>& path) {
  double L = 0;
  const CompositeConfig* prev = &from;
  for (const auto& c : path) {
    for (size_t a = 0; a < c.q.size(); ++a) L += (c.q[a] - prev->q[a]).norm();
    prev = &c;
  }
  return L;
}

// turns[k]: how many of the waypoints 1..k (of cs) the object's motion turns at:
// the step into the waypoint and the step out of it differ in direction (the
// translation and the rotation vector of the body-frame relative rotation, as one
// unit 6-vector), or one of them is no motion at all. The tracker moves the object
// on straight lines of this kind (ObjectPath: translation along a line, rotation
// about a body-fixed axis), so a stretch of waypoints without a turn is one such
// line already.
std::vector<int> objectTurns(const std::vector<CompositeConfig>& cs) {
  const size_t n = cs.size();
  std::vector<Eigen::Matrix<double, 6, 1>> dir(n > 0 ? n - 1 : 0);
  std::vector<char> still(dir.size(), 0);
  for (size_t k = 0; k + 1 < n; ++k) {
    const Pose &a = cs[k].object, &b = cs[k + 1].object;
    dir[k].head<3>() = b.translation() - a.translation();
    dir[k].tail<3>() = logSO3(a.linear().transpose() * b.linear());
    const double norm = dir[k].norm();
    still[k] = !(norm > 1e-12);
    if (!still[k]) dir[k] /= norm;
  }
  std::vector<int> turns(n, 0);
  for (size_t k = 1; k + 1 < n; ++k)
    turns[k] = turns[k - 1] + (still[k - 1] || still[k] || (dir[k] - dir[k - 1]).norm() > 1e-6);
  if (n > 1) turns[n - 1] = turns[n - 2];
  return turns;
}

}  // namespace

std::vector<PlanSegment> mergeTransfers(std::vector<PlanSegment> segments) {
  std::vector<PlanSegment> merged;
  for (auto& seg : segments) {
    if (!merged.empty() && seg.kind == PlanSegment::Kind::Transfer && merged.back().kind == PlanSegment::Kind::Transfer) {
      auto& last = merged.back();
      last.configs.insert(last.configs.end(), seg.configs.begin() + 1, seg.configs.end());
    } else {
      merged.push_back(std::move(seg));
    }
  }
  return merged;
}

void shortcutTransfers(std::vector<PlanSegment>& segments, const ClosedChainTracker& tracker, TrackerWorkspace& ws,
                       std::mt19937_64& rng, int attempts, const std::function<bool()>& stop) {
  for (auto& seg : segments) {
    if (seg.kind != PlanSegment::Kind::Transfer) continue;
    auto& cs = seg.configs;
    std::vector<int> turns = objectTurns(cs);
    for (int t = 0; t < attempts && cs.size() > 3 && !(stop && stop()); ++t) {
      std::uniform_int_distribution<size_t> pick(0, cs.size() - 1);
      size_t i = pick(rng), j = pick(rng);
      if (i > j) std::swap(i, j);
      if (j < i + 3) continue;
      // No turn strictly between i and j: the object already goes from cs[i] to cs[j]
      // on the line the tracker would take, and the shortcut would be the same motion.
      if (turns[j - 1] == turns[i]) continue;
      // A shortcut is kept only if shorter in joint space: the tracker stops as soon
      // as its waypoints before the last (which is snapped onto cs[j]) are already as
      // long, before checking them for collision (the verdict would be the same).
      const double old_length = jointLength(cs, i, j);
      TrackResult r = tracker.track(ws, cs[i], cs[j].object, false, {}, old_length);
      if (r.status != TrackStatus::Reached || !differingArms(r.waypoints.back(), cs[j], 1e-3).empty()) continue;
      std::vector<CompositeConfig>& repl = r.waypoints;  // moved into cs if kept, not copied
      repl.back() = cs[j];
      if (jointLength(cs[i], repl) >= old_length) continue;
      cs.erase(cs.begin() + i + 1, cs.begin() + j + 1);
      cs.insert(cs.begin() + i + 1, std::make_move_iterator(repl.begin()), std::make_move_iterator(repl.end()));
      turns = objectTurns(cs);
    }
  }
}

std::vector<PlanSegment> finishPlan(std::vector<PlanSegment> segments, const ClosedChainTracker& tracker,
                                    TrackerWorkspace& ws, std::mt19937_64& rng, int shortcut_attempts,
                                    const std::function<bool()>& stop) {
  std::vector<PlanSegment> plan = mergeTransfers(std::move(segments));
  shortcutTransfers(plan, tracker, ws, rng, shortcut_attempts, stop);
  return plan;
}

}  // namespace ikswitch
