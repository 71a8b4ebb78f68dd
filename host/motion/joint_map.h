#pragma once
// Which joint of a skeleton plays each part of a humanoid body (its hips, its left lower arm,
// ...): what retargeting (retarget.h) pairs across two skeletons. Built in for the rigs of
// Bandai-Namco, Mixamo (`mixamorig:` names), CMU and the mocapbank captures; guessed from the
// hierarchy and the usual words of joint names (hand, foot, head; left/right) for any other;
// or read from a map file.
#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "host/motion/bvh.h"

namespace emovae::motion {

// The body's parts, parents before children (role_parent).
enum Role : int {
  kHips, kSpine, kChest, kNeck, kHead,
  kShoulderL, kUpperArmL, kLowerArmL, kHandL, kUpperLegL, kLowerLegL, kFootL, kToesL,
  kShoulderR, kUpperArmR, kLowerArmR, kHandR, kUpperLegR, kLowerLegR, kFootR, kToesR,
  kRoleCount
};

const char* role_name(int role);  // "hips", "left lower arm", ...
int role_parent(int role);        // the part it hangs from; -1 for the hips
// Spine, neck, collar bones and toes may be missing (chains of other lengths); the rest not.
bool role_required(int role);

// A bad map: the message names the map (file or skeleton), the joint and what was expected.
class JointMapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JointMap {
  std::string source;                  // how it was found: "Mixamo, built in", "guessed from the names", a file
  std::array<int, kRoleCount> joint;   // the joint of each role; -1 where the skeleton has none
};

// The map of a skeleton: built in where its names are a known rig's (after any `prefix:`), else
// guessed. Throws JointMapError naming `name` (the clip) and the part it could not find.
JointMap find_joint_map(const Skeleton& skeleton, const std::string& name);

// A map file: a JSON object from the joint names of `target` (whose parts `target_map` gives) to
// joint names of `clip`, or null where the clip has no such joint. Every mapped joint of the
// target must be named; a required part cannot be null.
JointMap read_joint_map(const std::filesystem::path& file, const Skeleton& target, const JointMap& target_map,
                        const Skeleton& clip);

// One line per part, for a person to check: "Hips <- mixamorig:Hips", with the joints of the
// clip that no part takes (kept as they are).
std::string describe_joint_map(const JointMap& clip_map, const Skeleton& clip, const JointMap& target_map,
                               const Skeleton& target);

// -1 left, 1 right, 0 neither, from the name's usual spellings: Left/Right words, _L/_R, .L/.R,
// L_/R_, and a leading L or R before a capital (CMU's LHipJoint).
int joint_side(const std::string& name);

}  // namespace emovae::motion
