#pragma once
// Retargeting between two humanoid skeletons by global orientations (docs/method.md,
// "Clips of other skeletons"). Each side is a skeleton in a reference pose with its joint map.
// For each part of the body mapped on both sides, a constant correction C makes
//   Q_to(t) = W Q_from(t) W^T C
// where Q are the joints' world orientations and W turns the one world's up axis onto the
// other's. C puts `to` in `from`'s reference pose: `to`'s reference pose with each bone turned
// to point where `from`'s bone points, part by part from the hips down. A part takes its
// parent's turn, then the smallest rotation of its bone onto from's (a bent elbow straightens
// about its hinge). Where a second direction fixes the twist about the bone, both bone and
// that direction are aligned: the hips' and the chest's sideways axis (legs, arms), and the way
// the upper arms and legs bend (the lower bone across the upper where the joint is bent, else
// forward for an elbow and backward for a knee). Parts without a bone of their own (hands,
// head, a last toe) turn with their parent. Bones run from a part to the next part down its
// chain mapped on both sides, so chains of other lengths map by their ends.
// The hips' path is scaled by the ratio of the legs' lengths; clips are resampled (slerp) to
// `to`'s frame rate. The retargeting from b to a is the exact inverse of that from a to b.
#include <array>

#include <glm/mat3x3.hpp>

#include "host/motion/bvh.h"
#include "host/motion/joint_map.h"

namespace emovae::motion {

// One side: a skeleton, a pose of it (one frame; its frame time is the side's frame rate) and
// its joint map.
struct RigPose {
  Motion pose;
  JointMap map;
};

// The reference pose of a clip's skeleton: its rest pose (every rotation zero, position channels
// at the offsets) where that stands upright (the legs below the hips, the head above), as a T-
// or A-pose does; else the clip's first frame (a rig whose rest pose is no pose, like
// Bandai-Namco's, where every bone points along its parent's x axis). Throws where the rest pose
// is not upright and the clip has no frames.
RigPose reference_pose(const Motion& clip, JointMap map);

class Retargeting {
 public:
  Retargeting(const RigPose& from, const RigPose& to);

  // `clip` (on from's skeleton) on to's skeleton at to's frame rate: the mapped joints by their
  // corrected world orientations, every other joint's channels at to's reference pose, the hips
  // at the scaled position. Angles are the principal triple of each joint's order (the middle
  // one within 90 degrees), as the data set's clips and so the model's features have them.
  Motion apply(const Motion& clip) const;

  // `content` (on to's skeleton, any frame rate) with the change that takes `from_content` to
  // `from_generated` (both on from's skeleton at from's frame rate, frame for frame): each mapped
  // joint's world orientation turned by the change of its part (resampled to content's frames),
  // every other channel (unmapped joints, positions) exactly as in `content`. Angles are chosen
  // nearest the content's, so an unchanged joint keeps its values.
  Motion apply_change(const Motion& content, const Motion& from_content, const Motion& from_generated) const;

  double scale() const { return scale_; }

 private:
  RigPose from_, to_;
  glm::dmat3 world_;  // W: from's world axes onto to's
  double scale_ = 1.0;
  std::array<bool, kRoleCount> mapped_{};
  std::array<glm::dmat3, kRoleCount> correction_{};
};

}  // namespace emovae::motion
