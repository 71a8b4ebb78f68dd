#pragma once
// What pictures need to know of a body beyond its hierarchy: the joint a camera follows (the
// hips), a reference root that is not part of the body (the data set's joint_Root stays on the
// ground at the origin while the hips travel: drawing its bone gives a stray line), and the
// body parts by which a change is shown (from the joint names' usual words and their side,
// joint_map.h's joint_side).
#include <string>
#include <vector>

#include "host/motion/bvh.h"

namespace emovae::motion {

struct BodyLayout {
  int centre = 0;           // the hips (a joint named Hips, *_Hips or prefix:Hips), else the first joint
  int reference_root = -1;  // a first joint named *Root that is not drawn, or -1
  // Whether joint j's bone to its parent is part of the body (not from the reference root).
  std::vector<bool> bone_drawn;
};
BodyLayout body_layout(const Skeleton& skeleton);

struct BodyPart {
  std::string name;         // "head", "torso", "left arm", ... "other"
  std::vector<int> joints;  // joints with rotation channels, in file order
};
// The parts that have joints, in a fixed order: head, torso, left arm, right arm, left leg,
// right leg, other. The reference root is in none.
std::vector<BodyPart> body_parts(const Skeleton& skeleton);

}  // namespace emovae::motion
