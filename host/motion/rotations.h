#pragma once
// A joint's rotation channels <-> its local rotation matrix, for any order of three distinct
// axes (kinematics.h's convention: "Zrotation Xrotation Yrotation" is Rz * Rx * Ry, degrees).
#include <glm/mat3x3.hpp>

#include "host/motion/bvh.h"

namespace emovae::motion {

// The joint's local rotation in `frame` (identity for a joint without rotation channels).
glm::dmat3 local_rotation(const Joint& joint, const double* frame);

// Whether the joint's rotation channels are three distinct axes, so that any rotation can be
// written into them.
bool has_full_rotation(const Joint& joint);

// Writes `rotation` into the joint's rotation channels of `frame` (has_full_rotation must hold).
// Of the two angle triples that give a rotation, `near` (the joint's channels of another frame,
// or null) picks the one closest to its angles, each angle unwrapped to within 180 degrees of
// its own; without it, the middle angle lies in [-90, 90] and the others in (-180, 180] (the
// data set's convention).
void write_local_rotation(const Joint& joint, const glm::dmat3& rotation, double* frame, const double* near = nullptr);

}  // namespace emovae::motion
