// Feet on the ground (host/motion/foot_contact.h): two-bone IK on a leg of its own, then the
// planted frames, skate and keep_feet_planted on Bandai-Namco's walk (EMOVAE_DATA; skipped
// without it), on its own and through a model on both backends.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>

#include <glm/geometric.hpp>

#include "host/model/vae.h"
#include "host/motion/foot_contact.h"
#include "host/motion/joint_map.h"
#include "host/motion/kinematics.h"
#include "host/run/generation.h"
#include "support/backends.h"

namespace emovae::motion {
namespace {
namespace fs = std::filesystem;

// A leg of uneven bones whose knee is offset from the hip-ankle line, and a toe with an end site.
const char* kLeg = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT UpLeg
  {
    OFFSET 10 -5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Knee
    {
      OFFSET 0 -40 1
      CHANNELS 3 Xrotation Yrotation Zrotation
      JOINT Ankle
      {
        OFFSET 0 -42 -2
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT Toe
        {
          OFFSET 0 -6 12
          CHANNELS 3 Zrotation Xrotation Yrotation
          End Site
          {
            OFFSET 0 0 5
          }
        }
      }
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.0333333
3 90 -2 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
)";
const Leg kLegJoints{1, 2, 3, 4, false};

double rotation_gap(const glm::dmat3& a, const glm::dmat3& b) {
  double d = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(a[i][k] - b[i][k]));
  return d;
}

// Random bent poses of the leg (the hips turned too), each with its FK.
struct LegPose {
  std::vector<double> frame;
  Pose pose;
};
LegPose random_leg_pose(const Motion& leg, std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-50, 50);
  LegPose p{std::vector<double>(leg.values.begin(), leg.values.end()), {}};
  for (size_t c = 3; c < p.frame.size(); ++c) p.frame[c] = angle(rng);
  p.pose = forward_kinematics(leg.skeleton, p.frame.data());
  return p;
}

TEST(TwoBoneIk, AReachableTargetIsReachedWithEveryBoneItsLengthAndTheFootAsItWas) {
  const Motion leg = parse_bvh(kLeg, "leg");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    LegPose before = random_leg_pose(leg, rng);
    const glm::dvec3 hip = before.pose.joints[1], knee = before.pose.joints[2], ankle = before.pose.joints[3];
    const double thigh = glm::length(knee - hip), shin = glm::length(ankle - knee);
    // A target strictly inside the reachable shell, anywhere around the hip.
    const glm::dvec3 direction = glm::normalize(glm::dvec3(unit(rng), unit(rng), unit(rng)));
    const double reach = std::abs(thigh - shin) + 1.0 + (thigh + shin - std::abs(thigh - shin) - 2.0) * (0.5 + 0.5 * unit(rng));
    const glm::dvec3 target = hip + reach * direction;
    std::vector<double> frame = before.frame;
    ASSERT_TRUE(place_ankle(leg.skeleton, kLegJoints, target, frame.data()));
    const Pose after = forward_kinematics(leg.skeleton, frame.data());
    EXPECT_LT(glm::length(after.joints[3] - target), 0.01) << "trial " << trial;  // the issue's bar, in cm
    EXPECT_LT(glm::length(after.joints[1] - hip), 1e-9);
    EXPECT_NEAR(glm::length(after.joints[2] - after.joints[1]), thigh, 1e-9);
    EXPECT_NEAR(glm::length(after.joints[3] - after.joints[2]), shin, 1e-9);
    EXPECT_NEAR(glm::length(after.joints[4] - after.joints[3]), glm::length(before.pose.joints[4] - ankle), 1e-9);
    EXPECT_NEAR(glm::length(after.end_sites[4] - after.joints[4]), 5.0, 1e-9);
    EXPECT_LT(rotation_gap(after.rotations[3], before.pose.rotations[3]), 1e-9) << "the foot turned";
    // The knee turns about its own hinge only: the hinge (the normal of thigh and shin) is the same
    // axis of the thigh's frame before and after, so a knee that is a hinge stays one.
    const auto hinge_in_thigh = [](const Pose& p) {
      return glm::transpose(p.rotations[1]) * glm::normalize(glm::cross(p.joints[2] - p.joints[1], p.joints[3] - p.joints[2]));
    };
    if (glm::length(glm::cross(knee - hip, ankle - knee)) > 1e-3 * thigh * shin) {
      EXPECT_LT(glm::length(hinge_in_thigh(after) - hinge_in_thigh(before.pose)), 1e-9) << "trial " << trial;
    }
  }
}

// Near full stretch the knee's bend follows the target continuously: a target drawn out past the
// leg's reach in steps of 0.05% of the leg bends the knee by a small step each time and never
// snaps it straight (a hard clamp turns it by 3.6° over the last step before full stretch, the
// bend's slope being unbounded there), and below the soft band the target is reached exactly.
TEST(TwoBoneIk, AKneeNearFullStretchNeverSnaps) {
  const Motion leg = parse_bvh(kLeg, "leg");
  std::mt19937 rng(5);
  int tried = 0;
  for (int trial = 0; trial < 40; ++trial) {
    LegPose before = random_leg_pose(leg, rng);
    const glm::dvec3 hip = before.pose.joints[1];
    const double thigh = glm::length(before.pose.joints[2] - hip), shin = glm::length(before.pose.joints[3] - before.pose.joints[2]);
    const double full = thigh + shin;
    if (glm::length(before.pose.joints[3] - hip) > 0.98 * full) continue;  // a bent leg only
    ++tried;
    const glm::dvec3 direction = glm::normalize(glm::dvec3(0.2, -1.0, 0.1));
    double last_bend = NAN;
    for (int step = 0; step <= 80; ++step) {
      const double wanted = (0.98 + 0.0005 * step) * full;
      std::vector<double> frame = before.frame;
      ASSERT_TRUE(place_ankle(leg.skeleton, kLegJoints, hip + wanted * direction, frame.data()));
      const Pose after = forward_kinematics(leg.skeleton, frame.data());
      const double reach = glm::length(after.joints[3] - hip);
      if (wanted <= 0.99 * full) {
        EXPECT_NEAR(reach, wanted, 1e-6) << "trial " << trial << ", step " << step;
      }
      EXPECT_LT(reach, full);
      const glm::dvec3 a = after.joints[2] - after.joints[1], b = after.joints[3] - after.joints[2];
      const double bend = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) * 180 / std::numbers::pi;
      if (!std::isnan(last_bend)) {
        EXPECT_LT(std::abs(bend - last_bend), 0.6) << "trial " << trial << ", step " << step;
        EXPECT_LE(bend, last_bend + 1e-9) << "the knee bent more for a farther target";
      }
      last_bend = bend;
    }
  }
  EXPECT_GT(tried, 10);
}

TEST(TwoBoneIk, ATargetOutOfReachStraightensTheLegTowardItAndNothingIsNaN) {
  const Motion leg = parse_bvh(kLeg, "leg");
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    LegPose before = random_leg_pose(leg, rng);
    const glm::dvec3 hip = before.pose.joints[1];
    const double thigh = glm::length(before.pose.joints[2] - hip), shin = glm::length(before.pose.joints[3] - before.pose.joints[2]);
    const glm::dvec3 direction = glm::normalize(glm::dvec3(0.3, -1.0, 0.2 * trial / 50.0));
    std::vector<double> frame = before.frame;
    ASSERT_TRUE(place_ankle(leg.skeleton, kLegJoints, hip + 3.0 * (thigh + shin) * direction, frame.data()));
    const Pose after = forward_kinematics(leg.skeleton, frame.data());
    EXPECT_LT(glm::length(after.joints[3] - (hip + (thigh + shin) * direction)), 1e-6);  // straight, toward it
    const glm::dvec3 knee = after.joints[2] - hip;
    EXPECT_LT(glm::length(knee - glm::dot(knee, direction) * direction), 1e-6);  // the knee on the line
    for (double v : frame) ASSERT_TRUE(std::isfinite(v));
    // A target on the hip itself, and one at the ankle already: finite, the bones their lengths.
    for (const glm::dvec3& target : {hip, before.pose.joints[3]}) {
      std::vector<double> again = before.frame;
      place_ankle(leg.skeleton, kLegJoints, target, again.data());
      for (double v : again) ASSERT_TRUE(std::isfinite(v));
      const Pose p = forward_kinematics(leg.skeleton, again.data());
      EXPECT_NEAR(glm::length(p.joints[2] - p.joints[1]), thigh, 1e-9);
    }
  }
}

// Bandai-Namco's normal walk: the content.
class OnTheWalk : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* data = std::getenv("EMOVAE_DATA");
    if (!data || !fs::exists(fs::path(data) / "data")) GTEST_SKIP() << "EMOVAE_DATA is not set to the data set: skipped";
    data_ = fs::path(data) / "data";
    walk_ = read_bvh(data_ / "dataset-1_walk_normal_001.bvh");
    map_ = find_joint_map(walk_.skeleton, "walk");
    feet_ = find_feet(walk_, map_);
  }

  // A generated clip as a style model makes one: on the content's root path, its legs changed
  // (each ankle raised by `raise` cm, a crouch, and pulled under the hips by `shorten` of its
  // horizontal distance, shorter steps).
  Motion changed_legs(const Motion& content, double raise, double shorten) const {
    Motion out = content;
    for (size_t f = 0; f < out.frame_count; ++f) {
      const Pose pose = forward_kinematics(out.skeleton, out.frame(f));
      const glm::dvec3 hips = pose.joints[feet_.hips];
      for (const Leg& leg : feet_.legs) {
        const glm::dvec3 ankle = pose.joints[leg.foot];
        glm::dvec3 away = ankle - hips;
        away -= glm::dot(away, feet_.up) * feet_.up;
        place_ankle(out.skeleton, leg, ankle + raise * feet_.up - shorten * away, out.frame(f));
      }
    }
    return out;
  }

  double height(const glm::dvec3& p) const { return glm::dot(p, feet_.up); }

  // The largest change of any rotation channel from one frame to the next, in degrees.
  static double largest_jump(const Motion& m) {
    double worst = 0;
    for (size_t f = 1; f < m.frame_count; ++f)
      for (const Joint& j : m.skeleton.joints)
        for (size_t c = 0; c < j.channels.size(); ++c)
          if (is_rotation(j.channels[c]))
            worst = std::max(worst, std::abs(std::remainder(m.frame(f)[j.first_channel + c] - m.frame(f - 1)[j.first_channel + c], 360.0)));
    return worst;
  }

  fs::path data_;
  Motion walk_;
  JointMap map_;
  Feet feet_;
};

TEST_F(OnTheWalk, PlantedFramesAndSkateOfTheContent) {
  EXPECT_EQ(feet_.up, glm::dvec3(0, 1, 0));
  EXPECT_NEAR(feet_.scale, 1.0, 1e-3);  // the data set's body is the reference
  const Contacts planted = planted_frames(walk_, feet_);
  for (int k = 0; k < 2; ++k) {
    const size_t count = std::count(planted[k].begin(), planted[k].end(), true);
    EXPECT_GT(count, walk_.frame_count / 5) << "foot " << k;  // a walk stands on each foot about half of the time
    EXPECT_LT(count, walk_.frame_count * 4 / 5) << "foot " << k;
  }
  // A planted foot hardly moves: a few cm/s (the issue measured 4.0), far below the bar of 20.
  const double skate = foot_skate(walk_, feet_, planted);
  EXPECT_GT(skate, 0.1);
  EXPECT_LT(skate, 8.0);
  // Nothing marked: not measured.
  EXPECT_TRUE(std::isnan(foot_skate(walk_, feet_, {std::vector<bool>(walk_.frame_count), std::vector<bool>(walk_.frame_count)})));
}

TEST_F(OnTheWalk, ChangedLegsOnTheContentsPathSlideAndKeptFeetDoNot) {
  const Motion generated = changed_legs(walk_, 4.0, 0.3);
  const Contacts planted = planted_frames(walk_, feet_);
  const double content_skate = foot_skate(walk_, feet_, planted);
  EXPECT_GT(foot_skate(generated, feet_, planted), 3 * content_skate) << "the change must make the feet slide first";
  const Motion kept = keep_feet_planted(walk_, generated, feet_);
  EXPECT_LE(foot_skate(kept, feet_, planted), 1.5 * content_skate);  // the issue's bar
  const auto kept_toe = toe_paths(kept, feet_), content_toe = toe_paths(walk_, feet_);
  // Inside a contact the toe moves exactly as the content's does (its steps equal).
  for (int k = 0; k < 2; ++k)
    for (size_t f = 0; f + 1 < walk_.frame_count; ++f)
      if (planted[k][f] && planted[k][f + 1]) {
        const glm::dvec3 step = (kept_toe[k][f + 1] - kept_toe[k][f]) - (content_toe[k][f + 1] - content_toe[k][f]);
        EXPECT_LT(glm::length(step - glm::dot(step, feet_.up) * feet_.up), 0.01) << "foot " << k << " frame " << f;
      }
  double hips_drop = 0;
  for (size_t f = 0; f < walk_.frame_count; ++f) {
    for (int k = 0; k < 2; ++k)
      if (planted[k][f]) {
        EXPECT_NEAR(height(kept_toe[k][f]), height(content_toe[k][f]), 0.01) << "foot " << k << " frame " << f;
      }
    hips_drop += height(forward_kinematics(walk_.skeleton, walk_.frame(f)).joints[feet_.hips]) -
                 height(forward_kinematics(kept.skeleton, kept.frame(f)).joints[feet_.hips]);
  }
  // The crouch lowers the hips about as far as it raised the ankles, so the feet stay down.
  EXPECT_NEAR(hips_drop / double(walk_.frame_count), 4.0, 1.0);
  EXPECT_LE(largest_jump(kept), largest_jump(walk_) + 5.0);  // no new jumps
  // Shorter steps: the hips travel less far than the content's.
  const auto travel = [&](const Motion& m) {
    glm::dvec3 d = forward_kinematics(m.skeleton, m.frame(m.frame_count - 1)).joints[feet_.hips] -
                   forward_kinematics(m.skeleton, m.frame(0)).joints[feet_.hips];
    return glm::length(d - glm::dot(d, feet_.up) * feet_.up);
  };
  EXPECT_LT(travel(kept), 0.9 * travel(walk_));
}

TEST_F(OnTheWalk, AContactFromTheFirstFrameToTheLastIsHeld) {
  // The walk cut from the middle of a left-foot contact to the middle of a later one.
  const Contacts planted = planted_frames(walk_, feet_);
  std::vector<size_t> frames;
  for (size_t f = 0; f < walk_.frame_count; ++f)
    if (planted[0][f]) frames.push_back(f);
  ASSERT_GT(frames.size(), 20u);
  const size_t first = frames[3], last = frames[frames.size() - 4];
  Motion cut = walk_;
  cut.frame_count = last - first + 1;
  cut.values.assign(walk_.frame(first), walk_.frame(last) + walk_.skeleton.channel_count());
  const Contacts cut_planted = planted_frames(cut, feet_);
  ASSERT_TRUE(cut_planted[0].front());
  ASSERT_TRUE(cut_planted[0].back());
  const Motion kept = keep_feet_planted(cut, changed_legs(cut, 3.0, 0.3), feet_);
  for (double v : kept.values) ASSERT_TRUE(std::isfinite(v));
  const auto kept_toe = toe_paths(kept, feet_), content_toe = toe_paths(cut, feet_);
  for (size_t f : {size_t(0), size_t(1), cut.frame_count - 2, cut.frame_count - 1})
    EXPECT_NEAR(height(kept_toe[0][f]), height(content_toe[0][f]), 0.01) << "frame " << f;
  EXPECT_LE(foot_skate(kept, feet_, cut_planted), 1.5 * foot_skate(cut, feet_, cut_planted));
}

TEST_F(OnTheWalk, AnUnchangedClipComesBackExactly) {
  // As with --gain 0: the generated clip is the content; every joint stays where it was.
  const Motion kept = keep_feet_planted(walk_, walk_, feet_);
  for (size_t f = 0; f < walk_.frame_count; ++f) {
    const Pose a = forward_kinematics(walk_.skeleton, walk_.frame(f)), b = forward_kinematics(kept.skeleton, kept.frame(f));
    for (size_t j = 0; j < a.joints.size(); ++j) ASSERT_LT(glm::length(a.joints[j] - b.joints[j]), 1e-6) << "frame " << f;
  }
}

TEST_F(OnTheWalk, AClipWithNoPlantedFrameComesOutAsBefore) {
  // The walk in flight: carried forward 4 cm a frame more (120 cm/s), no foot is ever still.
  Motion flying = walk_;
  const int carrier = walk_.skeleton.joints[feet_.hips].first_channel;  // the hips' Xposition
  for (size_t f = 0; f < flying.frame_count; ++f) flying.frame(f)[carrier] += 4.0 * double(f);
  const Contacts planted = planted_frames(flying, feet_);
  ASSERT_EQ(std::count(planted[0].begin(), planted[0].end(), true) + std::count(planted[1].begin(), planted[1].end(), true), 0);
  const Motion generated = changed_legs(flying, 3.0, 0.3);
  EXPECT_EQ(keep_feet_planted(flying, generated, feet_).values, generated.values);
}

// Through a model: a walk made sad, feet kept, on both backends.
TEST_F(OnTheWalk, GenerationKeepsTheFeetOnBothBackends) {
  model::ModelConfig residual;
  residual.residual = true;  // as the default: the decoder's change is added to the content
  model::Model cpu_model(emovae::testing::cpu(), residual);
  cpu_model.parameters().initialize(4);
  model::Model gpu_model(emovae::testing::vulkan(), residual);
  gpu_model.parameters().initialize(4);
  const Motion style = read_bvh(data_ / "dataset-1_walk_sad_001.bvh");
  const std::vector<Motion> clips{walk_, style};
  const std::vector<std::string> names{"walk", "sad walk"};
  const std::vector<run::ClipPair> pairs{{0, 1, 3, 0.3f}};
  run::GenerationSettings settings{false, 1, walk_.skeleton.signature()};
  const auto on_cpu = run::generate(cpu_model, clips, names, pairs, settings);
  const auto on_gpu = run::generate(gpu_model, clips, names, pairs, settings);
  settings.foot_contact = false;
  const auto sliding = run::generate(cpu_model, clips, names, pairs, settings);
  const Contacts planted = planted_frames(walk_, feet_);
  const double content_skate = foot_skate(walk_, feet_, planted);
  EXPECT_GT(foot_skate(sliding[0], feet_, planted), 3 * content_skate) << "an untrained decoder's change must slide first";
  const auto cpu_toe = toe_paths(on_cpu[0], feet_), gpu_toe = toe_paths(on_gpu[0], feet_);
  for (const auto* clip : {&on_cpu[0], &on_gpu[0]}) EXPECT_LE(foot_skate(*clip, feet_, planted), 1.5 * content_skate);
  // The backends' features agree within 1e-4 (generation_test), so each angle within 1e-4
  // radians; over the chain from the root to a toe (8 joints of 3 angles, levers under 100 cm)
  // that is at most 0.24 cm, and the feet are held on the same path on both.
  for (int k = 0; k < 2; ++k)
    for (size_t f = 0; f < walk_.frame_count; ++f) ASSERT_LT(glm::length(cpu_toe[k][f] - gpu_toe[k][f]), 0.24) << "frame " << f;
  emovae::testing::expect_no_validation_messages();
}

}  // namespace
}  // namespace emovae::motion
