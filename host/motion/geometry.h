#pragma once
// Geometry of a humanoid body that retargeting (retarget.h) and foot contact (foot_contact.h)
// share: world axes, the smallest turn between two directions, a leg's length, and moving the
// hips by the joint that carries the root path.
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "host/motion/bvh.h"
#include "host/motion/joint_map.h"
#include "host/motion/kinematics.h"

namespace emovae::motion {

// The world axis (+-x, +-y or +-z) nearest the direction v.
glm::dvec3 snap_to_axis(const glm::dvec3& v);

// The smallest rotation taking direction u onto direction v (half a turn about a perpendicular
// axis where they are opposite).
glm::dmat3 turn_between(glm::dvec3 u, glm::dvec3 v);

// The left leg's length in a pose: hip to knee plus knee to ankle.
double leg_length(const Pose& pose, const JointMap& map);

// The joint whose position channels carry the hips' path: the hips where they have position
// channels, else the nearest joint above that has some; -1 for a skeleton without a root path.
int path_carrier(const Skeleton& s, int hips);

// Sets the position channels of path_carrier(s, hips) so that the hips' world position is
// `target` (nothing for a skeleton without a root path).
void place_hips(const Skeleton& s, int hips, const glm::dvec3& target, double* frame);

}  // namespace emovae::motion
