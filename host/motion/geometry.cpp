#include "host/motion/geometry.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace emovae::motion {

glm::dvec3 snap_to_axis(const glm::dvec3& v) {
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(v[a]) > std::abs(v[axis])) axis = a;
  glm::dvec3 out(0.0);
  out[axis] = v[axis] < 0 ? -1.0 : 1.0;
  return out;
}

glm::dmat3 turn_between(glm::dvec3 u, glm::dvec3 v) {
  u = glm::normalize(u);
  v = glm::normalize(v);
  const glm::dvec3 axis = glm::cross(u, v);
  const double s = glm::length(axis), c = glm::dot(u, v);
  if (s < 1e-12) {
    if (c > 0) return glm::dmat3(1.0);
    const glm::dvec3 p = glm::normalize(glm::cross(u, std::abs(u.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
    return 2.0 * glm::outerProduct(p, p) - glm::dmat3(1.0);
  }
  return glm::dmat3(glm::rotate(glm::dmat4(1.0), std::atan2(s, c), axis / s));
}

double leg_length(const Pose& pose, const JointMap& map) {
  const auto& p = pose.joints;
  return glm::length(p[map.joint[kLowerLegL]] - p[map.joint[kUpperLegL]]) +
         glm::length(p[map.joint[kFootL]] - p[map.joint[kLowerLegL]]);
}

int path_carrier(const Skeleton& s, int hips) {
  auto has_position = [&](int j) {
    for (Channel c : s.joints[j].channels)
      if (!is_rotation(c)) return true;
    return false;
  };
  int carrier = hips;
  while (carrier >= 0 && !has_position(carrier)) carrier = s.joints[carrier].parent;
  return carrier;
}

void place_hips(const Skeleton& s, int hips, const glm::dvec3& target, double* frame) {
  const int carrier = path_carrier(s, hips);
  if (carrier < 0) return;
  const Joint& joint = s.joints[carrier];
  for (size_t c = 0; c < joint.channels.size(); ++c)
    if (!is_rotation(joint.channels[c])) frame[joint.first_channel + c] = 0.0;
  const Pose pose = forward_kinematics(s, frame);
  const glm::dmat3 above = joint.parent < 0 ? glm::dmat3(1.0) : pose.rotations[joint.parent];
  const glm::dvec3 shift = glm::transpose(above) * (target - pose.joints[hips]);
  for (size_t c = 0; c < joint.channels.size(); ++c)
    if (!is_rotation(joint.channels[c])) frame[joint.first_channel + c] = shift[channel_axis(joint.channels[c])];
}

}  // namespace emovae::motion
