// OMPL components with their own RNG seeds (internal to the library).
//
// OMPL's samplers, planners and path simplifiers draw their seeds from one
// process-wide sequence, so the same query would give a different result on
// every call and in every thread. These take an explicit seed instead: a
// planning result depends on the planner's seed only.
#pragma once

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <cstdint>

namespace ikswitch {

class SeededRealVectorSampler : public ompl::base::RealVectorStateSampler {
 public:
  SeededRealVectorSampler(const ompl::base::StateSpace* space, std::uint_fast32_t seed)
      : ompl::base::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededRRTConnect : public ompl::geometric::RRTConnect {
 public:
  SeededRRTConnect(const ompl::base::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : ompl::geometric::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};

class SeededSimplifier : public ompl::geometric::PathSimplifier {
 public:
  SeededSimplifier(const ompl::base::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : ompl::geometric::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

/// A 32-bit OMPL seed from a 64-bit one.
inline std::uint_fast32_t ompl32(std::uint64_t seed) {
  return static_cast<std::uint_fast32_t>((seed ^ (seed >> 32)) & 0xffffffffu);
}

}  // namespace ikswitch
