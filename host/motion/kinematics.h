#pragma once
// Forward kinematics: world positions of every joint for one frame.
// Conventions (those of the data set, and of Blender's BVH importer for files like it):
// - a joint's local translation is its position channels where it has them (they replace
//   OFFSET), else its OFFSET;
// - rotation channels apply in the order listed: for "Zrotation Xrotation Yrotation" the local
//   rotation is Rz * Rx * Ry (angles in degrees), so a child's point p maps to
//   T * Rz * Rx * Ry * p in the parent's frame;
// - End Sites are extra points at their OFFSET from their joint.
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "host/motion/bvh.h"

namespace emovae::motion {

struct Pose {
  std::vector<glm::dvec3> joints;  // one per skeleton joint
  std::vector<glm::dvec3> end_sites;  // one per joint; equal to the joint where it has none
  std::vector<glm::dmat3> rotations;  // one per joint: its frame's orientation in the world
};

Pose forward_kinematics(const Skeleton& skeleton, const double* frame);

}  // namespace emovae::motion
