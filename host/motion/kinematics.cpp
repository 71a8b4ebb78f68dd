#include "host/motion/kinematics.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>

namespace emovae::motion {

Pose forward_kinematics(const Skeleton& skeleton, const double* frame) {
  const size_t n = skeleton.joints.size();
  std::vector<glm::dmat4> world(n);
  Pose pose;
  pose.joints.resize(n);
  pose.end_sites.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Joint& joint = skeleton.joints[i];
    glm::dvec3 translation = joint.offset;
    glm::dmat4 rotation(1.0);
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      const Channel channel = joint.channels[c];
      const double value = frame[joint.first_channel + c];
      if (!is_rotation(channel)) {
        translation[channel_axis(channel)] = value;
        continue;
      }
      glm::dvec3 axis(0.0);
      axis[channel_axis(channel)] = 1.0;
      rotation = glm::rotate(rotation, glm::radians(value), axis);
    }
    glm::dmat4 local = glm::translate(glm::dmat4(1.0), translation);
    // Position channels are translations of the joint itself: apply them before its rotation.
    local = local * rotation;
    world[i] = joint.parent < 0 ? local : world[joint.parent] * local;
    pose.joints[i] = glm::dvec3(world[i][3]);
    pose.end_sites[i] = joint.has_end_site ? glm::dvec3(world[i] * glm::dvec4(joint.end_site, 1.0)) : pose.joints[i];
  }
  return pose;
}

}  // namespace emovae::motion
