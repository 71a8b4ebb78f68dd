#include "host/motion/retarget.h"

#include <cmath>
#include <optional>
#include <stdexcept>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "host/motion/geometry.h"
#include "host/motion/kinematics.h"
#include "host/motion/rotations.h"

namespace emovae::motion {
namespace {

// The parts a part's bone may run to, nearest first (the first mapped on both sides, of
// nonzero length on both, is taken).
std::vector<int> bone_towards(int role) {
  switch (role) {
    case kHips: return {kSpine, kChest};
    case kSpine: return {kChest};
    case kChest: return {kNeck, kHead};
    case kNeck: return {kHead};
    case kShoulderL: return {kUpperArmL};
    case kUpperArmL: return {kLowerArmL};
    case kLowerArmL: return {kHandL};
    case kUpperLegL: return {kLowerLegL};
    case kLowerLegL: return {kFootL};
    case kFootL: return {kToesL};
    case kShoulderR: return {kUpperArmR};
    case kUpperArmR: return {kLowerArmR};
    case kLowerArmR: return {kHandR};
    case kUpperLegR: return {kLowerLegR};
    case kLowerLegR: return {kFootR};
    case kFootR: return {kToesR};
    default: return {};
  }
}

// The parts whose sideways axis (left minus right) fixes a part's twist about its bone.
std::optional<std::pair<int, int>> sideways_of(int role) {
  if (role == kHips) return std::pair{kUpperLegL, kUpperLegR};
  if (role == kChest) return std::pair{kUpperArmL, kUpperArmR};
  return std::nullopt;
}

// The upper arms and legs: the parts below them, and which way the limb bends.
struct Limb {
  int lower, end;
  bool bends_forward;
};
std::optional<Limb> limb_of(int role) {
  switch (role) {
    case kUpperArmL: return Limb{kLowerArmL, kHandL, true};
    case kUpperArmR: return Limb{kLowerArmR, kHandR, true};
    case kUpperLegL: return Limb{kLowerLegL, kFootL, false};
    case kUpperLegR: return Limb{kLowerLegR, kFootR, false};
    default: return std::nullopt;
  }
}

// The way a limb bends in a pose: its lower bone across its upper one where the joint is bent
// (15 degrees or more: the across part is sin 15 of the bone), else `straight` (the way such a
// limb bends from straight).
glm::dvec3 bend_of(const Pose& pose, const JointMap& map, int role, const Limb& limb, const glm::dvec3& straight) {
  const auto& p = pose.joints;
  const glm::dvec3 upper = glm::normalize(p[map.joint[limb.lower]] - p[map.joint[role]]);
  const glm::dvec3 lower = p[map.joint[limb.end]] - p[map.joint[limb.lower]];
  const glm::dvec3 across = lower - glm::dot(lower, upper) * upper;
  constexpr double kSin15 = 0.25881904510252074;
  return glm::length(across) > kSin15 * glm::length(lower) ? across : straight;
}

// A frame whose first axis is `along` and whose second lies in the plane of `along` and `side`.
std::optional<glm::dmat3> frame_of(const glm::dvec3& along, const glm::dvec3& side) {
  const glm::dvec3 e1 = glm::normalize(along);
  const glm::dvec3 rest = side - glm::dot(side, e1) * e1;
  if (!(glm::length(rest) > 1e-9 * glm::length(side))) return std::nullopt;  // zero or along: no second axis
  const glm::dvec3 e2 = glm::normalize(rest);
  return glm::dmat3(e1, e2, glm::cross(e1, e2));
}

std::vector<double> rest_frame(const Skeleton& s) {
  std::vector<double> frame(s.channel_count(), 0.0);
  for (const Joint& j : s.joints)
    for (size_t c = 0; c < j.channels.size(); ++c)
      if (!is_rotation(j.channels[c])) frame[j.first_channel + c] = j.offset[channel_axis(j.channels[c])];
  return frame;
}

// Frames per second of a frame time, to a thousandth: BVH files round their frame times
// (0.0333333, 0.00833333), and ratios of the rounded times would drift over a long clip.
double rate_of(double frame_time) { return std::round(1000.0 / frame_time) / 1000.0; }

// The frames of a clip of `frames` frames at `from_time` resampled at `to_time` over the same span.
size_t resampled_frames(size_t frames, double from_time, double to_time) {
  return size_t(std::floor(double(frames - 1) * rate_of(to_time) / rate_of(from_time) + 1e-9)) + 1;
}

// Where frame `k` of a clip at `to_time` per frame falls in one at `from_time` per frame of
// `from_frames` frames: the frame before and the weight of the one after.
std::pair<size_t, double> sample_at(size_t k, double to_time, double from_time, size_t from_frames) {
  const double u = double(k) * rate_of(from_time) / rate_of(to_time);
  const size_t f0 = std::min(size_t(std::floor(u + 1e-9)), from_frames - 1);
  return {f0, f0 + 1 < from_frames ? std::max(0.0, u - double(f0)) : 0.0};
}

glm::dmat3 blend(const glm::dmat3& a, const glm::dmat3& b, double w) {
  if (w == 0.0) return a;
  return glm::mat3_cast(glm::slerp(glm::quat_cast(a), glm::quat_cast(b), w));
}

// The part each joint of `s` carries (-1 for none): the parts mapped on both sides, by `map`.
std::vector<int> role_of_joints(const Skeleton& s, const JointMap& map, const std::array<bool, kRoleCount>& mapped) {
  std::vector<int> role(s.joints.size(), -1);
  for (int r = 0; r < kRoleCount; ++r)
    if (mapped[r]) role[map.joint[r]] = r;
  return role;
}

// Frame rates are compared to a thousandth of a frame per second (rate_of): a frame time must
// give at least that.
void check_frame_time(double frame_time, const std::string& what) {
  if (!(frame_time > 0 && frame_time <= 1000))
    throw std::invalid_argument("retargeting: " + what + " has a frame time of " + std::to_string(frame_time) +
                                " s; expected seconds in (0, 1000]");
}

void check_layout(const Motion& clip, const Skeleton& expected, const char* what) {
  check_frame_time(clip.frame_time, what);
  if (!clip.skeleton.same_layout(expected))
    throw std::invalid_argument(std::string("retargeting: ") + what + " is not on the skeleton it was set up for");
  if (clip.frame_count == 0) throw std::invalid_argument(std::string("retargeting: ") + what + " has no frames");
}

}  // namespace

RigPose reference_pose(const Motion& clip, JointMap map) {
  const Skeleton& s = clip.skeleton;
  std::vector<double> rest = rest_frame(s);
  const Pose pose = forward_kinematics(s, rest.data());
  const glm::dvec3 up = pose.joints[map.joint[kHead]] - pose.joints[map.joint[kHips]];
  bool upright = glm::length(up) > 0;
  for (int foot : {kFootL, kFootR}) {
    const glm::dvec3 leg = pose.joints[map.joint[foot]] - pose.joints[map.joint[kHips]];
    upright = upright && glm::length(leg) > 0 && glm::dot(glm::normalize(up), glm::normalize(leg)) < -0.5;
  }
  Motion reference{s, clip.frame_time, 1, {}};
  if (upright) reference.values = std::move(rest);
  else if (clip.frame_count > 0) reference.values.assign(clip.frame(0), clip.frame(0) + s.channel_count());
  else
    throw std::invalid_argument("the skeleton's rest pose does not stand upright (the head above the hips, the feet "
                                "below), so it cannot be the reference pose: give a clip of it (its first frame is taken)");
  return {std::move(reference), std::move(map)};
}

Retargeting::Retargeting(const RigPose& from, const RigPose& to) : from_(from), to_(to) {
  check_frame_time(from.pose.frame_time, "the one skeleton's reference pose");
  check_frame_time(to.pose.frame_time, "the other skeleton's reference pose");
  const Pose pf = forward_kinematics(from.pose.skeleton, from.pose.values.data());
  const Pose pt = forward_kinematics(to.pose.skeleton, to.pose.values.data());
  auto at = [](const Pose& p, const JointMap& m, int r) { return p.joints[m.joint[r]]; };
  world_ = turn_between(snap_to_axis(at(pf, from.map, kHead) - at(pf, from.map, kHips)),
                        snap_to_axis(at(pt, to.map, kHead) - at(pt, to.map, kHips)));
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) world_[i][k] = std::round(world_[i][k]);  // axes onto axes, exactly
  const double leg_from = leg_length(pf, from.map), leg_to = leg_length(pt, to.map);
  if (!(leg_from > 0 && leg_to > 0)) throw std::invalid_argument("retargeting: a skeleton's legs have no length");
  scale_ = leg_to / leg_from;
  for (int r = 0; r < kRoleCount; ++r) mapped_[r] = from.map.joint[r] >= 0 && to.map.joint[r] >= 0;

  // Elbows bend forward and knees backward: each side's body forward (left x up) says where a
  // straight limb would bend. Not normalised: where it is zero (legs on one spot), frame_of
  // finds no second axis and the bone's smallest turn stands.
  auto forward_of = [&](const Pose& p, const JointMap& m) {
    return glm::cross(at(p, m, kUpperLegL) - at(p, m, kUpperLegR), at(p, m, kChest) - at(p, m, kHips));
  };
  const glm::dvec3 forward_from = forward_of(pf, from.map), forward_to = forward_of(pt, to.map);

  std::array<glm::dmat3, kRoleCount> turn;  // to's reference pose turned onto from's, per part
  for (int r = 0; r < kRoleCount; ++r) {
    if (!mapped_[r]) continue;
    glm::dmat3 above(1.0);  // the parent part's turn
    for (int p = role_parent(r); p >= 0; p = role_parent(p))
      if (mapped_[p]) {
        above = turn[p];
        break;
      }
    auto bone = [&](int c) {
      return std::pair{world_ * (at(pf, from.map, c) - at(pf, from.map, r)), at(pt, to.map, c) - at(pt, to.map, r)};
    };
    std::optional<std::pair<glm::dvec3, glm::dvec3>> along;
    for (int c : bone_towards(r)) {
      if (!mapped_[c]) continue;
      auto [df, dt] = bone(c);
      // df is in from's world and units, dt in to's: each against its own legs, so the way back
      // picks the same bones.
      if (glm::length(df) > 1e-6 * leg_from && glm::length(dt) > 1e-6 * leg_to) {
        along = std::pair{df, dt};
        break;
      }
    }
    if (!along) {
      turn[r] = above;  // no bone of its own: it turns with its parent part
    } else {
      // The parent's turn, then the smallest turn of the bone onto from's: a bent elbow or knee
      // straightens about its hinge, as the parent's turn has placed it.
      turn[r] = turn_between(above * along->second, along->first) * above;
      // Where the twist about the bone is fixed by a second direction: the hips and the chest by
      // their sideways axis, the upper arms and legs by the way the limb bends.
      std::optional<std::pair<glm::dvec3, glm::dvec3>> second;
      if (auto side = sideways_of(r); side && mapped_[side->first] && mapped_[side->second]) {
        auto [f1, t1] = bone(side->first);
        auto [f2, t2] = bone(side->second);
        second = std::pair{f1 - f2, t1 - t2};
      } else if (auto limb = limb_of(r)) {
        const double hint = limb->bends_forward ? 1.0 : -1.0;
        second = std::pair{world_ * bend_of(pf, from.map, r, *limb, hint * forward_from),
                           bend_of(pt, to.map, r, *limb, hint * forward_to)};
      }
      if (second) {
        auto ff = frame_of(along->first, second->first), ft = frame_of(along->second, second->second);
        if (ff && ft) turn[r] = *ff * glm::transpose(*ft);
      }
    }
    const glm::dmat3 matched = turn[r] * pt.rotations[to.map.joint[r]];
    correction_[r] = world_ * glm::transpose(pf.rotations[from.map.joint[r]]) * glm::transpose(world_) * matched;
  }
}

Motion Retargeting::apply(const Motion& clip) const {
  check_layout(clip, from_.pose.skeleton, "the clip");
  const Skeleton& ts = to_.pose.skeleton;
  const double step = to_.pose.frame_time;
  const size_t frames = resampled_frames(clip.frame_count, clip.frame_time, step);
  // The source's world orientations of the mapped parts and its hips, frame by frame.
  std::vector<std::array<glm::dmat3, kRoleCount>> orientation(clip.frame_count);
  std::vector<glm::dvec3> hips(clip.frame_count);
  for (size_t f = 0; f < clip.frame_count; ++f) {
    const Pose p = forward_kinematics(clip.skeleton, clip.frame(f));
    for (int r = 0; r < kRoleCount; ++r)
      if (mapped_[r]) orientation[f][r] = p.rotations[from_.map.joint[r]];
    hips[f] = p.joints[from_.map.joint[kHips]];
  }
  const std::vector<int> role = role_of_joints(ts, to_.map, mapped_);
  const glm::dmat3 back = glm::transpose(world_);
  Motion out{ts, step, frames, {}};
  out.values.reserve(frames * ts.channel_count());
  std::vector<glm::dmat3> world(ts.joints.size());
  for (size_t k = 0; k < frames; ++k) {
    const auto [f0, w] = sample_at(k, step, clip.frame_time, clip.frame_count);
    const size_t f1 = std::min(f0 + 1, clip.frame_count - 1);
    std::vector<double> frame = to_.pose.values;
    for (size_t j = 0; j < ts.joints.size(); ++j) {
      const Joint& joint = ts.joints[j];
      const glm::dmat3 above = joint.parent < 0 ? glm::dmat3(1.0) : world[joint.parent];
      if (role[j] < 0) {
        world[j] = above * local_rotation(joint, frame.data());
        continue;
      }
      const int r = role[j];
      world[j] = world_ * blend(orientation[f0][r], orientation[f1][r], w) * back * correction_[r];
      write_local_rotation(joint, glm::transpose(above) * world[j], frame.data());
    }
    const glm::dvec3 h = hips[f0] + w * (hips[f1] - hips[f0]);
    place_hips(ts, to_.map.joint[kHips], scale_ * (world_ * h), frame.data());
    out.values.insert(out.values.end(), frame.begin(), frame.end());
  }
  return out;
}

Motion Retargeting::apply_change(const Motion& content, const Motion& from_content, const Motion& from_generated) const {
  check_layout(content, to_.pose.skeleton, "the content clip");
  check_layout(from_content, from_.pose.skeleton, "the retargeted content");
  check_layout(from_generated, from_.pose.skeleton, "the generated clip");
  if (from_content.frame_count != from_generated.frame_count)
    throw std::invalid_argument("retargeting: the generated clip has " + std::to_string(from_generated.frame_count) +
                                " frames, its content " + std::to_string(from_content.frame_count));
  // The change of each mapped part in to's world: W (Q_generated Q_content^T) W^T; the
  // corrections cancel.
  std::vector<std::array<glm::dmat3, kRoleCount>> change(from_content.frame_count);
  for (size_t f = 0; f < from_content.frame_count; ++f) {
    const Pose c = forward_kinematics(from_content.skeleton, from_content.frame(f));
    const Pose g = forward_kinematics(from_generated.skeleton, from_generated.frame(f));
    for (int r = 0; r < kRoleCount; ++r)
      if (mapped_[r]) {
        const int j = from_.map.joint[r];
        change[f][r] = world_ * g.rotations[j] * glm::transpose(c.rotations[j]) * glm::transpose(world_);
      }
  }
  const Skeleton& ts = content.skeleton;
  const std::vector<int> role = role_of_joints(ts, to_.map, mapped_);
  Motion out = content;
  std::vector<glm::dmat3> world(ts.joints.size());
  for (size_t k = 0; k < content.frame_count; ++k) {
    const auto [f0, w] = sample_at(k, content.frame_time, from_content.frame_time, from_content.frame_count);
    const size_t f1 = std::min(f0 + 1, from_content.frame_count - 1);
    const Pose before = forward_kinematics(ts, content.frame(k));
    for (size_t j = 0; j < ts.joints.size(); ++j) {
      const Joint& joint = ts.joints[j];
      const glm::dmat3 above = joint.parent < 0 ? glm::dmat3(1.0) : world[joint.parent];
      if (role[j] < 0) {
        world[j] = above * local_rotation(joint, content.frame(k));
        continue;
      }
      world[j] = blend(change[f0][role[j]], change[f1][role[j]], w) * before.rotations[j];
      write_local_rotation(joint, glm::transpose(above) * world[j], out.frame(k), content.frame(k));
    }
  }
  return out;
}

}  // namespace emovae::motion
