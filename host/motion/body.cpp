#include "host/motion/body.h"

#include <cctype>

#include "host/motion/joint_map.h"

namespace emovae::motion {

BodyLayout body_layout(const Skeleton& s) {
  BodyLayout b;
  if (!s.joints.empty() && s.joints[0].name.ends_with("Root")) b.reference_root = 0;
  for (size_t j = 0; j < s.joints.size(); ++j) {
    const std::string& name = s.joints[j].name;
    if (name == "Hips" || name.ends_with("_Hips") || name.ends_with(":Hips")) {
      b.centre = int(j);
      break;
    }
  }
  for (const Joint& j : s.joints) b.bone_drawn.push_back(j.parent >= 0 && j.parent != b.reference_root);
  return b;
}

std::vector<BodyPart> body_parts(const Skeleton& s) {
  std::vector<BodyPart> parts = {{"head", {}},     {"torso", {}},    {"left arm", {}}, {"right arm", {}},
                                 {"left leg", {}}, {"right leg", {}}, {"other", {}}};
  // Words of joint names, matched in lower case (UpperArm_L, upperarm_l, Left_Hand_L alike).
  auto has = [](const std::string& lower, std::initializer_list<const char*> words) {
    for (const char* w : words)
      if (lower.find(w) != std::string::npos) return true;
    return false;
  };
  const int reference_root = body_layout(s).reference_root;
  for (size_t j = 0; j < s.joints.size(); ++j) {
    const Joint& joint = s.joints[j];
    bool rotates = false;
    for (Channel c : joint.channels) rotates |= is_rotation(c);
    if (!rotates || int(j) == reference_root) continue;
    std::string n;
    for (char c : joint.name) n += char(std::tolower(static_cast<unsigned char>(c)));
    const int side = joint_side(joint.name);
    size_t part = 6;
    if (has(n, {"head", "neck"})) part = 0;
    else if (has(n, {"hips", "spine", "chest", "pelvis"})) part = 1;
    else if (side != 0 && has(n, {"shoulder", "arm", "hand", "elbow", "wrist", "clavicle", "finger", "thumb"})) part = side < 0 ? 2 : 3;
    else if (side != 0 && has(n, {"leg", "foot", "toe", "knee", "ankle", "thigh"})) part = side < 0 ? 4 : 5;
    parts[part].joints.push_back(int(j));
  }
  std::vector<BodyPart> used;
  for (auto& p : parts)
    if (!p.joints.empty()) used.push_back(std::move(p));
  return used;
}

}  // namespace emovae::motion
