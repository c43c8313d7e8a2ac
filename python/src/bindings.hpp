// The parts of the module ikswitch._core, one per pipeline stage (bind_*.cpp).
#pragma once

#include <pybind11/pybind11.h>

#include <ikswitch/model/geometry.hpp>

namespace ikswitch::py_bind {

void bindModel(pybind11::module_& m);      // bind_model.cpp: RigidBody, Arm
void bindCollision(pybind11::module_& m);  // bind_collision.cpp: CollisionWorld
void bindPlanning(pybind11::module_& m);   // bind_planning.cpp: the system, tracking, the planners, statics
void bindStage2(pybind11::module_& m);     // bind_stage2.cpp: placements and their statics on their own
void bindTiming(pybind11::module_& m);     // bind_timing.cpp: the timing of a segment

/// A collision shape as a dict (link, name, type, size, pose).
pybind11::dict shapeDict(const PlacedShape& s);

}  // namespace ikswitch::py_bind
