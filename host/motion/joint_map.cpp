#include "host/motion/joint_map.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/motion/rotations.h"

namespace emovae::motion {
namespace {

struct RoleInfo {
  const char* name;
  int parent;
  bool required;
};
constexpr std::array<RoleInfo, kRoleCount> kRoles = {{
    {"hips", -1, true},
    {"spine", kHips, false},
    {"chest", kSpine, true},
    {"neck", kChest, false},
    {"head", kNeck, true},
    {"left collar bone", kChest, false},
    {"left upper arm", kShoulderL, true},
    {"left lower arm", kUpperArmL, true},
    {"left hand", kLowerArmL, true},
    {"left upper leg", kHips, true},
    {"left lower leg", kUpperLegL, true},
    {"left foot", kLowerLegL, true},
    {"left toes", kFootL, false},
    {"right collar bone", kChest, false},
    {"right upper arm", kShoulderR, true},
    {"right lower arm", kUpperArmR, true},
    {"right hand", kLowerArmR, true},
    {"right upper leg", kHips, true},
    {"right lower leg", kUpperLegR, true},
    {"right foot", kLowerLegR, true},
    {"right toes", kFootR, false},
}};

// A known rig: the joint name of each part ("" where it has none, in role order, the names
// compared after any `prefix:`), and names that tell it from the others.
struct Rig {
  const char* name;
  std::array<const char*, kRoleCount> joints;
  std::vector<const char*> markers;
};

const std::vector<Rig>& known_rigs() {
  static const std::vector<Rig> rigs = {
      {"Bandai-Namco",
       {"Hips", "Spine", "Chest", "Neck", "Head", "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L", "UpperLeg_L",
        "LowerLeg_L", "Foot_L", "Toes_L", "Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R", "UpperLeg_R", "LowerLeg_R",
        "Foot_R", "Toes_R"},
       {}},
      // mocapbank's LeftShoulder is the upper arm (LeftCollar is the collar bone); no toes.
      {"mocapbank",
       {"Hips", "Chest", "Chest2", "Neck", "Head", "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist", "LeftHip",
        "LeftKnee", "LeftAnkle", "", "RightCollar", "RightShoulder", "RightElbow", "RightWrist", "RightHip", "RightKnee",
        "RightAnkle", ""},
       {}},
      // CMU: LowerBack, LHipJoint and Neck sit where their parents are (zero offsets); Neck1 is the
      // neck's bone.
      {"CMU",
       {"Hips", "Spine", "Spine1", "Neck1", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftUpLeg",
        "LeftLeg", "LeftFoot", "LeftToeBase", "RightShoulder", "RightArm", "RightForeArm", "RightHand", "RightUpLeg",
        "RightLeg", "RightFoot", "RightToeBase"},
       {"LowerBack", "LHipJoint"}},
      {"Mixamo",
       {"Hips", "Spine", "Spine2", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftUpLeg",
        "LeftLeg", "LeftFoot", "LeftToeBase", "RightShoulder", "RightArm", "RightForeArm", "RightHand", "RightUpLeg",
        "RightLeg", "RightFoot", "RightToeBase"},
       {}},
  };
  return rigs;
}

std::string without_prefix(const std::string& name) {
  const auto colon = name.rfind(':');
  return colon == std::string::npos ? name : name.substr(colon + 1);
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool has_word(const std::string& lower_name, std::initializer_list<const char*> words) {
  for (const char* w : words)
    if (lower_name.find(w) != std::string::npos) return true;
  return false;
}

std::vector<int> depths(const Skeleton& s) {
  std::vector<int> d(s.joints.size(), 0);
  for (size_t j = 0; j < s.joints.size(); ++j) d[j] = s.joints[j].parent < 0 ? 0 : d[s.joints[j].parent] + 1;
  return d;
}

bool is_ancestor(const Skeleton& s, int ancestor, int joint) {
  for (int j = s.joints[joint].parent; j >= 0; j = s.joints[j].parent)
    if (j == ancestor) return true;
  return false;
}

// The child of `ancestor` on the way down to `joint`.
int child_towards(const Skeleton& s, int ancestor, int joint) {
  while (s.joints[joint].parent != ancestor) joint = s.joints[joint].parent;
  return joint;
}

int common_ancestor(const Skeleton& s, int a, int b) {
  for (int j = a; j >= 0; j = s.joints[j].parent)
    if (j == b || is_ancestor(s, j, b)) return j;
  return -1;
}

std::string joint_list(const Skeleton& s) {
  std::string out;
  for (size_t j = 0; j < s.joints.size() && j < 12; ++j) out += (j ? ", " : "") + s.joints[j].name;
  if (s.joints.size() > 12) out += ", ... (" + std::to_string(s.joints.size()) + " joints)";
  return out;
}

// Every required part mapped, to a joint that can take any rotation, each part below its
// parent part, no joint twice.
void check_joint_map(const JointMap& map, const Skeleton& s, const std::string& name) {
  for (int r = 0; r < kRoleCount; ++r) {
    const int j = map.joint[r];
    if (j < 0) {
      if (role_required(r))
        throw JointMapError(name + ": no joint for the " + role_name(r) + " (" + map.source +
                            "); a map must name every part of the body but the spine, neck, collar bones and toes: "
                            "give one with --joint-map (a JSON object from the model's joint names to this clip's)");
      continue;
    }
    const Joint& joint = s.joints[j];
    if (!has_full_rotation(joint))
      throw JointMapError(name + ": joint '" + joint.name + "' (the " + role_name(r) +
                          ") has no three distinct rotation channels (" + map.source + ")");
    for (int p = role_parent(r); p >= 0; p = role_parent(p))
      if (map.joint[p] >= 0) {
        if (!is_ancestor(s, map.joint[p], j))
          throw JointMapError(name + ": joint '" + joint.name + "' (the " + role_name(r) + ") is not below '" +
                              s.joints[map.joint[p]].name + "' (the " + role_name(p) + ") in the hierarchy (" +
                              map.source + ")");
        break;
      }
    for (int q = 0; q < r; ++q)
      if (map.joint[q] == j)
        throw JointMapError(name + ": joint '" + joint.name + "' is both the " + role_name(q) + " and the " +
                            role_name(r) + " (" + map.source + ")");
  }
}

std::optional<JointMap> built_in_map(const Skeleton& s) {
  std::vector<std::string> names;
  for (const Joint& j : s.joints) names.push_back(without_prefix(j.name));
  auto find = [&](const std::string& n) {
    auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : int(it - names.begin());
  };
  for (const Rig& rig : known_rigs()) {
    JointMap map{std::string(rig.name) + ", built in", {}};
    bool all = std::all_of(rig.markers.begin(), rig.markers.end(), [&](const char* m) { return find(m) >= 0; });
    for (int r = 0; r < kRoleCount && all; ++r) {
      map.joint[r] = *rig.joints[r] ? find(rig.joints[r]) : -1;
      all = !*rig.joints[r] || map.joint[r] >= 0;
    }
    if (all) return map;
  }
  return std::nullopt;
}

// The hands, feet and head by their words, the rest by the hierarchy: the lower arm is the
// hand's parent (past twist joints), the chest where the arms branch, the hips where the legs do.
JointMap guessed_map(const Skeleton& s, const std::string& name) {
  JointMap map{"guessed from the names", {}};
  map.joint.fill(-1);
  const std::vector<int> depth = depths(s);
  auto shallowest = [&](int side, std::initializer_list<const char*> words, std::initializer_list<const char*> not_words) {
    int best = -1;
    for (size_t j = 0; j < s.joints.size(); ++j) {
      const std::string n = lower(without_prefix(s.joints[j].name));
      if (joint_side(s.joints[j].name) != side || !has_word(n, words) || has_word(n, not_words)) continue;
      if (best < 0 || depth[j] < depth[best]) best = int(j);
    }
    return best;
  };
  auto missing = [&](const std::string& what) {
    return JointMapError(name + ": could not guess which joint is the " + what + " from the joint names (" +
                         joint_list(s) + "): give a map with --joint-map (a JSON object from the model's joint names "
                         "to this clip's)");
  };
  auto limb_parent = [&](int j) {  // the nearest ancestor that is not a twist or roll joint
    for (j = s.joints[j].parent; j >= 0; j = s.joints[j].parent)
      if (!has_word(lower(s.joints[j].name), {"twist", "roll"})) return j;
    return -1;
  };
  map.joint[kHead] = shallowest(0, {"head"}, {"top", "end", "nub"});
  if (map.joint[kHead] < 0) throw missing("head");
  for (int side : {-1, 1}) {
    const int offset = side < 0 ? 0 : kShoulderR - kShoulderL;
    const std::string word = side < 0 ? "left " : "right ";
    const int hand = shallowest(side, {"hand", "wrist"}, {"thumb", "index", "middle", "ring", "pinky", "finger"});
    const int foot = shallowest(side, {"foot", "ankle"}, {"toe"});
    if (hand < 0) throw missing(word + "hand");
    if (foot < 0) throw missing(word + "foot");
    map.joint[kHandL + offset] = hand;
    map.joint[kLowerArmL + offset] = limb_parent(hand);
    if (map.joint[kLowerArmL + offset] >= 0) map.joint[kUpperArmL + offset] = limb_parent(map.joint[kLowerArmL + offset]);
    map.joint[kFootL + offset] = foot;
    map.joint[kLowerLegL + offset] = limb_parent(foot);
    if (map.joint[kLowerLegL + offset] >= 0) map.joint[kUpperLegL + offset] = limb_parent(map.joint[kLowerLegL + offset]);
    for (size_t j = 0; j < s.joints.size(); ++j)
      if (s.joints[j].parent == foot && (map.joint[kToesL + offset] < 0 || has_word(lower(s.joints[j].name), {"toe", "ball"})))
        map.joint[kToesL + offset] = int(j);
    for (int r : {kUpperArmL, kUpperLegL})
      if (map.joint[r + offset] < 0) throw missing(role_name(r + offset));
  }
  map.joint[kChest] = common_ancestor(s, map.joint[kUpperArmL], map.joint[kUpperArmR]);
  map.joint[kHips] = common_ancestor(s, map.joint[kUpperLegL], map.joint[kUpperLegR]);
  // The arms and legs branch from their common ancestor: neither arm (leg) is below the other.
  auto branches_of = [&](int joint, int a, int b) { return joint >= 0 && is_ancestor(s, joint, a) && is_ancestor(s, joint, b); };
  if (!branches_of(map.joint[kHips], map.joint[kUpperLegL], map.joint[kUpperLegR]))
    throw missing("hips (where the legs branch, neither leg below the other)");
  if (!branches_of(map.joint[kChest], map.joint[kUpperArmL], map.joint[kUpperArmR]) ||
      !is_ancestor(s, map.joint[kHips], map.joint[kChest]) || !is_ancestor(s, map.joint[kChest], map.joint[kHead]))
    throw missing("chest (where the arms branch, below the head and above the hips)");
  for (int offset : {0, kShoulderR - kShoulderL}) {
    const int shoulder = child_towards(s, map.joint[kChest], map.joint[kUpperArmL + offset]);
    if (shoulder != map.joint[kUpperArmL + offset]) map.joint[kShoulderL + offset] = shoulder;
  }
  const int spine = child_towards(s, map.joint[kHips], map.joint[kChest]);
  if (spine != map.joint[kChest]) map.joint[kSpine] = spine;
  const int neck = child_towards(s, map.joint[kChest], map.joint[kHead]);
  if (neck != map.joint[kHead]) map.joint[kNeck] = neck;
  return map;
}

}  // namespace

const char* role_name(int role) { return kRoles[role].name; }
int role_parent(int role) { return kRoles[role].parent; }
bool role_required(int role) { return kRoles[role].required; }

int joint_side(const std::string& full_name) {
  const std::string name = without_prefix(full_name);
  const std::string n = lower(name);
  if (n.find("left") != std::string::npos) return -1;
  if (n.find("right") != std::string::npos) return 1;
  const size_t size = n.size();
  // hand_l, hand.L, "Bip01 L Hand" (3ds Max's Biped), l_hand_jnt.
  auto marked = [&](const char* mark) {
    return n.ends_with(mark) || n.find(std::string(mark) + "_") != std::string::npos ||
           n.find(std::string(mark) + " ") != std::string::npos;
  };
  for (const char* mark : {"_l", ".l", " l"})
    if (marked(mark)) return -1;
  for (const char* mark : {"_r", ".r", " r"})
    if (marked(mark)) return 1;
  if (size > 2 && (n.starts_with("l_") || n.starts_with("l."))) return -1;
  if (size > 2 && (n.starts_with("r_") || n.starts_with("r."))) return 1;
  // LHipJoint, RThumb: a capital L or R followed by another capital.
  if (name.size() > 1 && std::isupper(static_cast<unsigned char>(name[1]))) {
    if (name[0] == 'L') return -1;
    if (name[0] == 'R') return 1;
  }
  return 0;
}

JointMap find_joint_map(const Skeleton& skeleton, const std::string& name) {
  JointMap map;
  if (auto built_in = built_in_map(skeleton)) map = *built_in;
  else map = guessed_map(skeleton, name);
  check_joint_map(map, skeleton, name);
  return map;
}

JointMap read_joint_map(const std::filesystem::path& file, const Skeleton& target, const JointMap& target_map,
                        const Skeleton& clip) {
  const std::string where = file.string();
  std::ifstream in(file);
  if (!in) throw JointMapError(where + ": cannot read the joint map");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw JointMapError(where + ": not JSON: " + e.what());
  }
  if (!json.is_object())
    throw JointMapError(where + ": expected a JSON object from the model's joint names to the clip's (or null)");
  auto joint_named = [](const Skeleton& s, const std::string& n) {
    for (size_t j = 0; j < s.joints.size(); ++j)
      if (s.joints[j].name == n) return int(j);
    return -1;
  };
  std::string mapped_names;
  for (int r = 0; r < kRoleCount; ++r)
    if (target_map.joint[r] >= 0) mapped_names += (mapped_names.empty() ? "" : ", ") + target.joints[target_map.joint[r]].name;
  for (const auto& [key, value] : json.items()) {
    const int t = joint_named(target, key);
    if (t < 0 || std::find(target_map.joint.begin(), target_map.joint.end(), t) == target_map.joint.end())
      throw JointMapError(where + ": '" + key + "' is not one of the model's body joints (" + mapped_names + ")");
    if (!value.is_null() && !value.is_string())
      throw JointMapError(where + ": '" + key + "' maps to " + value.dump() + "; expected a joint name of the clip or null");
  }
  JointMap map{where, {}};
  map.joint.fill(-1);
  for (int r = 0; r < kRoleCount; ++r) {
    if (target_map.joint[r] < 0) continue;
    const std::string& key = target.joints[target_map.joint[r]].name;
    if (!json.contains(key))
      throw JointMapError(where + ": the model's joint '" + key + "' (the " + role_name(r) +
                          ") is neither mapped nor named missing (null)");
    if (json[key].is_null()) continue;
    const std::string value = json[key].get<std::string>();
    map.joint[r] = joint_named(clip, value);
    if (map.joint[r] < 0)
      throw JointMapError(where + ": '" + key + "' maps to '" + value + "', which is not a joint of the clip (" +
                          joint_list(clip) + ")");
  }
  check_joint_map(map, clip, where);
  return map;
}

std::string describe_joint_map(const JointMap& clip_map, const Skeleton& clip, const JointMap& target_map,
                               const Skeleton& target) {
  std::ostringstream out;
  out << "joint map (" << clip_map.source << "):\n";
  std::vector<bool> taken(clip.joints.size(), false);
  for (int r = 0; r < kRoleCount; ++r) {
    if (target_map.joint[r] < 0) continue;
    out << "  " << target.joints[target_map.joint[r]].name << " <- ";
    if (clip_map.joint[r] >= 0) {
      out << clip.joints[clip_map.joint[r]].name << "\n";
      taken[clip_map.joint[r]] = true;
    } else {
      out << "(none: kept at the model's reference pose)\n";
    }
  }
  std::vector<std::string> kept;
  for (size_t j = 0; j < clip.joints.size(); ++j)
    if (!taken[j]) kept.push_back(clip.joints[j].name);
  if (!kept.empty()) {
    out << "  kept as in the clip (" << kept.size() << "):";
    for (const auto& k : kept) out << " " << k;
    out << "\n";
  }
  return out.str();
}

}  // namespace emovae::motion
