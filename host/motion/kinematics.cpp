#include "host/motion/kinematics.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>

#include "host/motion/rotations.h"

namespace emovae::motion {

Pose forward_kinematics(const Skeleton& skeleton, const double* frame) {
  const size_t n = skeleton.joints.size();
  std::vector<glm::dmat4> world(n);
  Pose pose;
  pose.joints.resize(n);
  pose.end_sites.resize(n);
  pose.rotations.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Joint& joint = skeleton.joints[i];
    glm::dvec3 translation = joint.offset;
    for (size_t c = 0; c < joint.channels.size(); ++c)
      if (!is_rotation(joint.channels[c])) translation[channel_axis(joint.channels[c])] = frame[joint.first_channel + c];
    glm::dmat4 local = glm::translate(glm::dmat4(1.0), translation);
    // Position channels are translations of the joint itself: apply them before its rotation.
    local = local * glm::dmat4(local_rotation(joint, frame));
    world[i] = joint.parent < 0 ? local : world[joint.parent] * local;
    pose.joints[i] = glm::dvec3(world[i][3]);
    pose.rotations[i] = glm::dmat3(world[i]);
    pose.end_sites[i] = joint.has_end_site ? glm::dvec3(world[i] * glm::dvec4(joint.end_site, 1.0)) : pose.joints[i];
  }
  return pose;
}

}  // namespace emovae::motion
