// Clips of other skeletons: Euler angles of every axis order, joint maps (built in, guessed, from
// a file, and their refusals), retargeting between Bandai-Namco's skeleton and real captures on
// Mixamo's, mocapbank's and CMU's, and generation through them. The captures are
// ../shared/datasets/other-skeletons (tests skip without them); Bandai-Namco's skeleton comes
// from EMOVAE_DATA (skipped without it).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "host/motion/foot_contact.h"
#include "host/motion/joint_map.h"
#include "host/motion/kinematics.h"
#include "host/motion/retarget.h"
#include "host/motion/rotations.h"
#include "host/run/generation.h"
#include "support/backends.h"

namespace emovae::motion {
namespace {
namespace fs = std::filesystem;

double wrapped(double degrees) { return degrees - 360.0 * std::round(degrees / 360.0); }

// The largest difference of two rotation matrices' elements (acos of the trace would lose half
// the digits near zero).
// The angle between two orientations in degrees, from ||A - B|| = 2 sqrt(2) sin(angle / 2), which
// keeps its digits near zero.
double rotation_angle(const glm::dmat3& a, const glm::dmat3& b) {
  double squares = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) squares += (a[i][k] - b[i][k]) * (a[i][k] - b[i][k]);
  return glm::degrees(2.0 * std::asin(std::min(1.0, std::sqrt(squares) / (2.0 * std::sqrt(2.0)))));
}

double difference(const glm::dmat3& a, const glm::dmat3& b) {
  double d = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(a[i][k] - b[i][k]));
  return d;
}

TEST(RotationsTest, EveryAxisOrderWritesBackTheSameAngles) {
  const Channel axes[3] = {Channel::Xrotation, Channel::Yrotation, Channel::Zrotation};
  const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> outer(-179.0, 179.0), middle(-89.0, 89.0);
  for (const auto& order : orders) {
    Joint joint;
    joint.name = "j";
    joint.channels = {Channel::Xposition, axes[order[0]], Channel::Yposition, axes[order[1]], axes[order[2]]};
    for (int trial = 0; trial < 50; ++trial) {
      double frame[5] = {1.0, outer(rng), 2.0, middle(rng), outer(rng)};
      const glm::dmat3 r = local_rotation(joint, frame);
      double out[5] = {1.0, 0, 2.0, 0, 0};
      write_local_rotation(joint, r, out);
      for (int c : {1, 3, 4}) EXPECT_NEAR(out[c], frame[c], 1e-9) << "order " << order[0] << order[1] << order[2];
      EXPECT_EQ(out[0], 1.0);  // position channels untouched
      // The other triple of the same rotation, unwrapped: chosen when it is the one nearest.
      double other[5] = {1.0, frame[1] + 180.0 + 360.0, 2.0, 180.0 - frame[3], frame[4] - 180.0};
      EXPECT_LT(difference(local_rotation(joint, other), r), 1e-12);
      write_local_rotation(joint, r, out, other);
      for (int c : {1, 3, 4}) EXPECT_NEAR(out[c], other[c], 1e-9);
    }
  }
  Joint two{"two", -1, {}, {Channel::Xrotation, Channel::Yrotation}};
  EXPECT_FALSE(has_full_rotation(two));
  double values[2] = {0, 0};
  EXPECT_THROW(write_local_rotation(two, glm::dmat3(1.0), values), std::invalid_argument);
}

fs::path other_skeletons() { return EMOVAE_OTHER_SKELETONS; }

// CMU's hierarchy (DeepMotionEditing/deep-motion-editing, style_transfer/data/xia_test), in its
// rest pose: Y up, facing +Z, zero offsets where its joints share a place.
const char* kCmu = R"(HIERARCHY
ROOT Hips
{
OFFSET 0 0 0
CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
JOINT LHipJoint
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT LeftUpLeg
{
OFFSET 1.36306 -1.79463 0.83929
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT LeftLeg
{
OFFSET 2.44811 -6.72613 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT LeftFoot
{
OFFSET 2.5622 -7.03959 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT LeftToeBase
{
OFFSET 0.15764 -0.43311 2.32255
CHANNELS 3 Zrotation Yrotation Xrotation
End Site
{
OFFSET 0 0 0
}
}
}
}
}
}
JOINT RHipJoint
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT RightUpLeg
{
OFFSET -1.30552 -1.79463 0.83929
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT RightLeg
{
OFFSET -2.54253 -6.98555 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT RightFoot
{
OFFSET -2.56826 -7.05623 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT RightToeBase
{
OFFSET -0.16473 -0.45259 2.36315
CHANNELS 3 Zrotation Yrotation Xrotation
End Site
{
OFFSET 0 0 0
}
}
}
}
}
}
JOINT LowerBack
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT Spine
{
OFFSET 0.02827 2.03559 -0.19338
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT Spine1
{
OFFSET 0.05672 2.04885 -0.04275
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT Neck
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT Neck1
{
OFFSET -0.05417 1.74624 0.17202
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT Head
{
OFFSET 0.10407 1.76136 -0.12397
CHANNELS 3 Zrotation Yrotation Xrotation
End Site
{
OFFSET 0 0 0
}
}
}
}
JOINT LeftShoulder
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT LeftArm
{
OFFSET 3.36241 1.20089 -0.31121
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT LeftForeArm
{
OFFSET 4.983 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT LeftHand
{
OFFSET 3.48356 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT LThumb
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
End Site
{
OFFSET 0 0 0
}
}
}
}
}
}
JOINT RightShoulder
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT RightArm
{
OFFSET -3.1366 1.37405 -0.40465
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT RightForeArm
{
OFFSET -5.2419 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT RightHand
{
OFFSET -3.44417 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT RThumb
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
End Site
{
OFFSET 0 0 0
}
}
}
}
}
}
}
}
}
}
MOTION
Frames: 1
Frame Time: 0.00833333
)";

Motion cmu_rest() {
  std::string text = kCmu;
  for (int c = 0; c < 6 + 26 * 3; ++c) text += c ? " 0" : "0";
  return parse_bvh(text + "\n", "cmu");
}

// The same skeleton under other names, so that no built-in map knows it.
Skeleton renamed(Skeleton s) {
  for (Joint& j : s.joints) {
    const auto colon = j.name.rfind(':');
    j.name = (colon == std::string::npos ? j.name : j.name.substr(colon + 1)) + "_jnt";
  }
  return s;
}

std::string joint_of(const Skeleton& s, const JointMap& map, int role) {
  return map.joint[role] < 0 ? "(none)" : s.joints[map.joint[role]].name;
}

class Captures : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(other_skeletons() / "mixamo_freebvh.bvh"))
      GTEST_SKIP() << "no captures of other skeletons at " << other_skeletons() << ": skipped";
    mixamo_ = read_bvh(other_skeletons() / "mixamo_freebvh.bvh");
    mocapbank_ = read_bvh(other_skeletons() / "mocapbank.bvh");
  }
  Motion mixamo_, mocapbank_;
};

TEST_F(Captures, BuiltInMapsKnowTheRealRigs) {
  const JointMap mx = find_joint_map(mixamo_.skeleton, "mixamo");
  EXPECT_EQ(mx.source, "Mixamo, built in");
  EXPECT_EQ(joint_of(mixamo_.skeleton, mx, kChest), "mixamorig:Spine2");
  EXPECT_EQ(joint_of(mixamo_.skeleton, mx, kUpperArmL), "mixamorig:LeftArm");
  EXPECT_EQ(joint_of(mixamo_.skeleton, mx, kToesR), "mixamorig:RightToeBase");
  const JointMap mb = find_joint_map(mocapbank_.skeleton, "mocapbank");
  EXPECT_EQ(mb.source, "mocapbank, built in");
  EXPECT_EQ(joint_of(mocapbank_.skeleton, mb, kShoulderL), "LeftCollar");
  EXPECT_EQ(joint_of(mocapbank_.skeleton, mb, kUpperArmL), "LeftShoulder");  // not the collar bone here
  EXPECT_EQ(mb.joint[kToesL], -1);
  const Motion cmu = cmu_rest();
  const JointMap cm = find_joint_map(cmu.skeleton, "cmu");
  EXPECT_EQ(cm.source, "CMU, built in");
  EXPECT_EQ(joint_of(cmu.skeleton, cm, kNeck), "Neck1");
  // What is printed for a person to check: every part, and the joints kept as they are.
  const std::string text = describe_joint_map(mx, mixamo_.skeleton, mx, mixamo_.skeleton);
  EXPECT_NE(text.find("mixamorig:LeftForeArm <- mixamorig:LeftForeArm"), std::string::npos) << text;
  EXPECT_NE(text.find("kept as in the clip (34): mixamorig:Spine1"), std::string::npos) << text;
}

TEST_F(Captures, MapsAreGuessedFromTheNamesAndTheHierarchy) {
  for (const Motion* clip : {&mixamo_, &mocapbank_}) {
    const Skeleton other = renamed(clip->skeleton);
    const JointMap built_in = find_joint_map(clip->skeleton, "clip");
    const JointMap guessed = find_joint_map(other, "renamed clip");
    EXPECT_EQ(guessed.source, "guessed from the names");
    for (int r = 0; r < kRoleCount; ++r)
      EXPECT_EQ(guessed.joint[r], built_in.joint[r]) << role_name(r) << " of " << clip->skeleton.joints.size() << " joints";
  }
  // CMU's zero-length joints: the guess takes the first joint of each chain, a valid map all the same.
  const Skeleton cmu = renamed(cmu_rest().skeleton);
  const JointMap guessed = find_joint_map(cmu, "cmu");
  EXPECT_EQ(joint_of(cmu, guessed, kHandL), "LeftHand_jnt");
  EXPECT_EQ(joint_of(cmu, guessed, kUpperLegR), "RightUpLeg_jnt");
  EXPECT_EQ(joint_of(cmu, guessed, kChest), "Spine1_jnt");
  EXPECT_EQ(joint_side("LHipJoint"), -1);
  EXPECT_EQ(joint_side("LowerBack"), 0);
  EXPECT_EQ(joint_side("upperarm.R"), 1);
  EXPECT_EQ(joint_side("Toes_L"), -1);
  EXPECT_EQ(joint_side("Bip01 L Hand"), -1);  // 3ds Max's Biped
  EXPECT_EQ(joint_side("Bip01 R Thigh"), 1);
  EXPECT_EQ(joint_side("Control Rig"), 0);
  // Names without the words of a hand: no guess, and the message says what to do.
  Skeleton bare = mocapbank_.skeleton;
  for (size_t j = 0; j < bare.joints.size(); ++j) bare.joints[j].name = "b" + std::to_string(j);
  try {
    find_joint_map(bare, "bare.bvh");
    FAIL() << "a skeleton without joint words was mapped";
  } catch (const JointMapError& e) {
    EXPECT_NE(std::string(e.what()).find("bare.bvh: could not guess which joint is the head"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--joint-map"), std::string::npos) << e.what();
  }
  // The head and the right arm hanging below the left upper arm: the arms' common ancestor is an
  // arm itself, no chest to branch from, said as such.
  auto chain = [](const std::vector<std::string>& names, const std::string& inner) {
    std::string text;
    for (const auto& n : names) text += "JOINT " + n + "\n{\nOFFSET 0 -1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
    text += inner.empty() ? "End Site\n{\nOFFSET 0 -1 0\n}\n" : inner;
    for (size_t i = 0; i < names.size(); ++i) text += "}\n";
    return text;
  };
  std::string hanging = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n" +
                              chain({"Spine", "LeftArm"}, chain({"LeftForeArm", "LeftHand"}, "") + chain({"Neck", "Head"}, "") +
                                                               chain({"RightArm", "RightForeArm", "RightHand"}, "")) +
                              chain({"LeftUpLeg", "LeftLeg", "LeftFoot"}, "") + chain({"RightUpLeg", "RightLeg", "RightFoot"}, "") +
                              "}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n";
  for (int c = 0; c < 6 + 15 * 3; ++c) hanging += "0 ";  // the root's 6 channels, 15 joints' 3 each
  try {
    find_joint_map(parse_bvh(hanging, "hanging.bvh").skeleton, "hanging.bvh");
    FAIL() << "an arm below the other arm was mapped";
  } catch (const JointMapError& e) {
    EXPECT_NE(std::string(e.what()).find("hanging.bvh: could not guess which joint is the chest"), std::string::npos) << e.what();
  }
}

class MapFile : public Captures {
 protected:
  // A map from Mixamo's joints (as the target) to mocapbank's, as the built-in maps pair them.
  nlohmann::json complete() {
    const JointMap mx = find_joint_map(mixamo_.skeleton, "mixamo"), mb = find_joint_map(mocapbank_.skeleton, "mocapbank");
    nlohmann::json json = nlohmann::json::object();
    for (int r = 0; r < kRoleCount; ++r)
      json[mixamo_.skeleton.joints[mx.joint[r]].name] =
          mb.joint[r] < 0 ? nlohmann::json(nullptr) : nlohmann::json(mocapbank_.skeleton.joints[mb.joint[r]].name);
    return json;
  }
  JointMap read(const nlohmann::json& json) {
    const fs::path path = fs::temp_directory_path() / ("emovae_map_" + std::to_string(::getpid()) + ".json");
    std::ofstream(path) << json.dump();
    struct Remove {
      fs::path p;
      ~Remove() { fs::remove(p); }
    } remove{path};
    return read_joint_map(path, mixamo_.skeleton, find_joint_map(mixamo_.skeleton, "mixamo"), mocapbank_.skeleton);
  }
  std::string refusal(const nlohmann::json& json) {
    try {
      read(json);
    } catch (const JointMapError& e) {
      return e.what();
    }
    return "(accepted)";
  }
};

TEST_F(MapFile, AMapFileIsReadAndEveryGapIsRefusedNamingTheJoint) {
  const JointMap mb = find_joint_map(mocapbank_.skeleton, "mocapbank");
  EXPECT_EQ(read(complete()).joint, mb.joint);
  auto json = complete();
  json.erase("mixamorig:LeftForeArm");
  EXPECT_NE(refusal(json).find("the model's joint 'mixamorig:LeftForeArm' (the left lower arm) is neither mapped nor "
                               "named missing (null)"),
            std::string::npos)
      << refusal(json);
  json = complete();
  json["mixamorig:LeftForeArm"] = nullptr;
  EXPECT_NE(refusal(json).find("no joint for the left lower arm"), std::string::npos) << refusal(json);
  json = complete();
  json["mixamorig:Tail"] = "Hips";
  EXPECT_NE(refusal(json).find("'mixamorig:Tail' is not one of the model's body joints"), std::string::npos);
  json = complete();
  json["mixamorig:Head"] = "Skull";
  EXPECT_NE(refusal(json).find("'mixamorig:Head' maps to 'Skull', which is not a joint of the clip"), std::string::npos);
  json = complete();
  json["mixamorig:LeftForeArm"] = "RightElbow";
  EXPECT_NE(refusal(json).find("joint 'RightElbow' (the left lower arm) is not below 'LeftShoulder' (the left upper arm)"),
            std::string::npos)
      << refusal(json);
  json = complete();
  json["mixamorig:Neck"] = 3;
  EXPECT_NE(refusal(json).find("expected a joint name of the clip or null"), std::string::npos);
  EXPECT_NE(refusal(nlohmann::json::array()).find("expected a JSON object"), std::string::npos);
}

// Bandai-Namco's walk, and its skeleton in the walk's first frame as the model's reference pose.
class WithBandaiNamco : public Captures {
 protected:
  void SetUp() override {
    Captures::SetUp();
    if (IsSkipped()) return;
    const char* data = std::getenv("EMOVAE_DATA");
    if (!data || !fs::exists(fs::path(data) / "data")) GTEST_SKIP() << "EMOVAE_DATA is not set to the data set: skipped";
    walk_ = read_bvh(fs::path(data) / "data" / "dataset-1_walk_normal_001.bvh");
    style_ = read_bvh(fs::path(data) / "data" / "dataset-1_walk_sad_001.bvh");
    rig_ = reference_pose(walk_, find_joint_map(walk_.skeleton, "walk"));
  }
  RigPose own(const Motion& clip) { return reference_pose(clip, find_joint_map(clip.skeleton, "clip")); }

  Motion walk_, style_;
  RigPose rig_;
};

TEST_F(WithBandaiNamco, AClipToEachForeignSkeletonAndBackIsItself) {
  EXPECT_EQ(rig_.map.source, "Bandai-Namco, built in");
  for (const Motion& foreign : {mixamo_, mocapbank_, cmu_rest()}) {
    const RigPose there = own(foreign);
    const Motion on_foreign = Retargeting(rig_, there).apply(walk_);
    ASSERT_TRUE(on_foreign.skeleton.same_layout(foreign.skeleton));
    EXPECT_EQ(on_foreign.frame_time, foreign.frame_time);  // CMU's 120 fps: resampled there and back
    const Motion back = Retargeting(there, rig_).apply(on_foreign);
    ASSERT_TRUE(back.skeleton.same_layout(walk_.skeleton));
    ASSERT_EQ(back.frame_count, walk_.frame_count);
    double worst = 0;
    size_t compared = 0;
    for (int r = 0; r < kRoleCount; ++r) {
      if (there.map.joint[r] < 0) continue;  // mocapbank's toes: none to carry them
      const Joint& joint = walk_.skeleton.joints[rig_.map.joint[r]];
      for (size_t c = 0; c < joint.channels.size(); ++c) {
        if (!is_rotation(joint.channels[c])) continue;
        for (size_t f = 0; f < walk_.frame_count; ++f) {
          worst = std::max(worst, std::abs(wrapped(back.frame(f)[joint.first_channel + c] - walk_.frame(f)[joint.first_channel + c])));
          ++compared;
        }
      }
    }
    // The issue's bar is 0.5 degrees per joint angle; the retargeting is exact but for rounding
    // (measured: below 1e-9 degrees), so anything above 1e-6 is a fault.
    EXPECT_LT(worst, 1e-6) << foreign.skeleton.joints.size() << " joints";
    EXPECT_GT(compared, 18u * 3 * walk_.frame_count);
    const Pose a = forward_kinematics(walk_.skeleton, walk_.frame(100)), b = forward_kinematics(back.skeleton, back.frame(100));
    EXPECT_LT(glm::length(a.joints[rig_.map.joint[kHips]] - b.joints[rig_.map.joint[kHips]]), 1e-6);
  }
}

// Bandai-Namco's walk on a skeleton of the same bones with every joint's axes turned at random,
// other Euler orders, inches instead of centimetres and the position channels after the
// rotations (they stay: the data set's bone lengths vary by a few micrometres over a clip).
Motion turned_axes(const Motion& walk, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1, 1);
  const Skeleton& s = walk.skeleton;
  std::vector<glm::dmat3> turn(s.joints.size());
  for (auto& t : turn) t = glm::dmat3(glm::rotate(glm::dmat4(1.0), unit(rng) * 3.1, glm::normalize(glm::dvec3(unit(rng), unit(rng), unit(rng)) + 1e-3)));
  const Channel rotations[6][3] = {{Channel::Xrotation, Channel::Yrotation, Channel::Zrotation},
                                   {Channel::Yrotation, Channel::Zrotation, Channel::Xrotation},
                                   {Channel::Zrotation, Channel::Yrotation, Channel::Xrotation},
                                   {Channel::Xrotation, Channel::Zrotation, Channel::Yrotation},
                                   {Channel::Yrotation, Channel::Xrotation, Channel::Zrotation},
                                   {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation}};
  constexpr double inch = 1.0 / 2.54;
  Motion out{{}, walk.frame_time, walk.frame_count, {}};
  size_t column = 0;
  for (size_t j = 0; j < s.joints.size(); ++j) {
    Joint joint = s.joints[j];
    const glm::dmat3 above = joint.parent < 0 ? glm::dmat3(1.0) : turn[joint.parent];
    joint.offset = inch * (glm::transpose(above) * joint.offset);
    joint.channels.assign(rotations[j % 6], rotations[j % 6] + 3);
    for (Channel c : {Channel::Zposition, Channel::Xposition, Channel::Yposition}) joint.channels.push_back(c);
    joint.first_channel = column;
    column += joint.channels.size();
    out.skeleton.joints.push_back(joint);
  }
  out.values.resize(walk.frame_count * column);
  for (size_t f = 0; f < walk.frame_count; ++f) {
    const Pose pose = forward_kinematics(s, walk.frame(f));
    for (size_t j = 0; j < s.joints.size(); ++j) {
      const Joint& joint = out.skeleton.joints[j];
      const int p = joint.parent;
      // The same world frame, turned: G' = G T, so the local rotation is T_p^T L T.
      const glm::dmat3 local = glm::transpose(p < 0 ? glm::dmat3(1.0) : pose.rotations[p] * turn[p]) * (pose.rotations[j] * turn[j]);
      write_local_rotation(joint, local, out.frame(f));
      const glm::dvec3 above = p < 0 ? glm::dvec3(0.0) : pose.joints[p];
      const glm::dmat3 frame_above = p < 0 ? glm::dmat3(1.0) : pose.rotations[p] * turn[p];
      const glm::dvec3 t = inch * (glm::transpose(frame_above) * (pose.joints[j] - above));
      for (int k = 0; k < 3; ++k) out.frame(f)[joint.first_channel + 3 + k] = t[(k + 2) % 3];
    }
  }
  return out;
}

TEST_F(WithBandaiNamco, ASkeletonWithOtherAxesOrdersAndUnitsGivesTheSameWorldPositions) {
  for (uint32_t seed : {1u, 2u}) {
    const Motion turned = turned_axes(walk_, seed);
    const Pose check = forward_kinematics(turned.skeleton, turned.frame(50)), original = forward_kinematics(walk_.skeleton, walk_.frame(50));
    for (size_t j = 0; j < original.joints.size(); ++j)
      ASSERT_LT(glm::length(check.joints[j] * 2.54 - original.joints[j]), 1e-6) << "the synthetic skeleton itself, joint " << j;
    const Motion back = Retargeting(own(turned), rig_).apply(turned);
    double worst = 0;
    for (size_t f = 0; f < walk_.frame_count; ++f) {
      const Pose a = forward_kinematics(walk_.skeleton, walk_.frame(f)), b = forward_kinematics(back.skeleton, back.frame(f));
      for (int r = 0; r < kRoleCount; ++r)
        worst = std::max(worst, glm::length(a.joints[rig_.map.joint[r]] - b.joints[rig_.map.joint[r]]));
    }
    EXPECT_LT(worst, 1e-6) << "centimetres, seed " << seed;
  }
}

TEST_F(WithBandaiNamco, AClipOfAnotherFrameRateIsResampledToTheModelsAndBack) {
  // The walk at 60 fps (each frame twice) retargets to the 30 fps frames themselves.
  Motion doubled{walk_.skeleton, walk_.frame_time / 2, 2 * walk_.frame_count - 1, {}};
  for (size_t f = 0; f < doubled.frame_count; ++f) {
    const double* from = walk_.frame((f + 1) / 2);
    doubled.values.insert(doubled.values.end(), from, from + walk_.skeleton.channel_count());
  }
  RigPose rig60 = rig_;
  rig60.pose.frame_time = doubled.frame_time;
  const Motion at30 = Retargeting(rig60, rig_).apply(doubled);
  ASSERT_EQ(at30.frame_count, walk_.frame_count);
  EXPECT_NEAR(at30.frame_time, walk_.frame_time, 1e-12);
  for (size_t f = 0; f < walk_.frame_count; f += 7) {
    const Pose a = forward_kinematics(walk_.skeleton, walk_.frame(f)), b = forward_kinematics(at30.skeleton, at30.frame(f));
    EXPECT_LT(glm::length(a.joints[rig_.map.joint[kHandL]] - b.joints[rig_.map.joint[kHandL]]), 1e-6) << "frame " << f;
  }
  // A change made at 30 fps comes back on the 60 fps clip: no change gives its own values.
  const Motion same = Retargeting(rig_, rig60).apply_change(doubled, at30, at30);
  for (size_t k = 0; k < same.values.size(); ++k) ASSERT_NEAR(same.values[k], doubled.values[k], 1e-9) << k;
}

TEST_F(WithBandaiNamco, NoChangeGivesTheContentClipBackOnItsOwnSkeleton) {
  const RigPose there = own(mixamo_);
  const Motion on_model = Retargeting(there, rig_).apply(mixamo_);
  EXPECT_EQ(on_model.frame_count, mixamo_.frame_count);
  const Motion same = Retargeting(rig_, there).apply_change(mixamo_, on_model, on_model);
  ASSERT_TRUE(same.skeleton.same_layout(mixamo_.skeleton));
  for (size_t k = 0; k < same.values.size(); ++k) ASSERT_NEAR(same.values[k], mixamo_.values[k], 1e-9) << k;
}

// A model with random weights: the property holds for any model.
class ThroughAForeignSkeleton : public WithBandaiNamco {
 protected:
  void SetUp() override {
    WithBandaiNamco::SetUp();
    if (IsSkipped()) return;
    model::ModelConfig config;
    config.residual = true;
    config.set_styles(data::paper_styles());
    model_ = std::make_unique<model::Model>(testing::cpu(), config);
    model_->parameters().initialize(11);
    settings_.skeleton = walk_.skeleton.signature();
    rig_text_ = format_bvh(rig_.pose);
    settings_.rig = rig_text_;
  }
  Motion generate(const Motion& content, run::GenerationSettings settings) {
    return run::generate(*model_, {content, style_}, {"content.bvh", "style.bvh"}, {{0, 1, 3, 0.3f}}, settings).front();
  }
  std::unique_ptr<model::Model> model_;
  run::GenerationSettings settings_;
  std::string rig_text_;
};

TEST_F(ThroughAForeignSkeleton, GeneratingOnMixamoEqualsGeneratingOnTheClip) {
  // The retargeting alone: kept feet are found on each clip's own skeleton (its own toes, which
  // Mixamo places elsewhere than Bandai-Namco), so the two paths would differ by design there.
  run::GenerationSettings settings = settings_;
  settings.foot_contact = false;
  const Motion direct = generate(walk_, settings);
  const RigPose mixamo = own(mixamo_);
  const Motion walk_on_mixamo = Retargeting(rig_, mixamo).apply(walk_);
  std::string told;
  settings.tell = [&](const std::string& text) { told += text; };
  const Motion through = generate(walk_on_mixamo, settings);
  EXPECT_NE(told.find("content.bvh: retargeted onto the model's skeleton by its joint map (Mixamo, built in)"), std::string::npos) << told;
  ASSERT_TRUE(through.skeleton.same_layout(mixamo_.skeleton));
  ASSERT_EQ(through.frame_count, walk_.frame_count);
  const Motion back = Retargeting(mixamo, rig_).apply(through);
  // World orientations of the body's joints: the model may turn the reference root (joint_Root),
  // which no other rig has; the hips' world orientation carries that turn through Mixamo.
  double sum = 0, worst = 0, moved = 0;
  size_t n = 0;
  for (size_t f = 0; f < walk_.frame_count; ++f) {
    const Pose a = forward_kinematics(walk_.skeleton, direct.frame(f)), b = forward_kinematics(walk_.skeleton, back.frame(f)),
               c = forward_kinematics(walk_.skeleton, walk_.frame(f));
    for (int r = 0; r < kRoleCount; ++r) {
      const int j = rig_.map.joint[r];
      const double d = rotation_angle(a.rotations[j], b.rotations[j]);
      sum += d, worst = std::max(worst, d), ++n;
      moved += rotation_angle(a.rotations[j], c.rotations[j]);
    }
  }
  // The issue's bar is 1 degree mean; the two paths agree but for rounding, so the test holds
  // them to 1e-6 degrees for every joint and frame.
  EXPECT_LT(worst, 1e-6) << "degrees; mean " << sum / double(n);
  EXPECT_GT(moved / double(n), 0.1) << "the model changes the walk, so the comparison means something";
}

TEST_F(ThroughAForeignSkeleton, ARealMixamoCaptureComesBackOnItsOwnSkeleton) {
  const Motion sad = generate(mixamo_, settings_);
  ASSERT_TRUE(sad.skeleton.same_layout(mixamo_.skeleton));
  EXPECT_EQ(sad.skeleton.joints.size(), 55u);
  EXPECT_EQ(sad.frame_count, 69u);
  EXPECT_EQ(sad.frame_time, mixamo_.frame_time);
  for (size_t j = 0; j < sad.skeleton.joints.size(); ++j) EXPECT_EQ(sad.skeleton.joints[j].offset, mixamo_.skeleton.joints[j].offset);
  const JointMap map = find_joint_map(mixamo_.skeleton, "mixamo");
  // Every joint the map leaves out comes back as it was, and every position channel but the
  // hips' (whose path follows the generated legs, the feet kept planted).
  double mapped_change = 0, hips_moved = 0;
  for (size_t j = 0; j < mixamo_.skeleton.joints.size(); ++j) {
    const Joint& joint = mixamo_.skeleton.joints[j];
    const bool mapped = std::find(map.joint.begin(), map.joint.end(), int(j)) != map.joint.end();
    for (size_t f = 0; f < mixamo_.frame_count; ++f)
      for (size_t c = 0; c < joint.channels.size(); ++c) {
        const size_t at = joint.first_channel + c;
        const double change = std::abs(wrapped(sad.frame(f)[at] - mixamo_.frame(f)[at]));
        if (int(j) == map.joint[kHips] && !is_rotation(joint.channels[c])) hips_moved += change;
        else if (!mapped || !is_rotation(joint.channels[c])) ASSERT_EQ(sad.frame(f)[at], mixamo_.frame(f)[at]) << joint.name;
        else mapped_change += change;
      }
  }
  EXPECT_GT(mapped_change, 0.0);
  EXPECT_GT(hips_moved, 0.0);
  const Feet feet = find_feet(mixamo_, map);
  const Contacts planted = planted_frames(mixamo_, feet);
  EXPECT_LT(foot_skate(sad, feet, planted), 1.5 * foot_skate(mixamo_, feet, planted)) << "cm/s, against the capture's";
  // It reads back as the same skeleton (what Blender imports).
  const Motion again = parse_bvh(format_bvh(sad), "sad.bvh");
  EXPECT_TRUE(again.skeleton.same_layout(mixamo_.skeleton));
  EXPECT_EQ(again.values, sad.values);
  // The mocapbank capture too: 19 joints, no toes.
  const Motion raised = run::generate(*model_, {mocapbank_, style_}, {"mocapbank.bvh", "style.bvh"}, {{0, 1, 2, 0.3f}}, settings_).front();
  EXPECT_TRUE(raised.skeleton.same_layout(mocapbank_.skeleton));
  EXPECT_EQ(raised.frame_count, mocapbank_.frame_count);
}

TEST_F(ThroughAForeignSkeleton, ACheckpointWithoutARigRefusesOtherSkeletonsSayingWhy) {
  run::GenerationSettings settings = settings_;
  settings.rig.clear();
  try {
    generate(mixamo_, settings);
    FAIL() << "generated without a rig";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("content.bvh: another skeleton than the model was trained on"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("train it again to take clips of other skeletons"), std::string::npos) << e.what();
  }
  // Gain is checked where generation starts, for every caller.
  settings = settings_;
  for (float gain : {std::nanf(""), 1e6f, -1.0f}) {
    settings.gain = gain;
    EXPECT_THROW(generate(walk_, settings), std::invalid_argument) << gain;
  }
}

}  // namespace
}  // namespace emovae::motion
