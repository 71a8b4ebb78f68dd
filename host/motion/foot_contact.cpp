#include "host/motion/foot_contact.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "host/motion/geometry.h"
#include "host/motion/kinematics.h"
#include "host/motion/retarget.h"
#include "host/motion/rotations.h"

namespace emovae::motion {
namespace {

// Gaps of at most this many frames inside a contact are part of it: a toe that rolls past the
// speed bar for a frame is still the same step, and two spans of one step would ask the IK for
// two offsets a frame apart.
constexpr size_t kGapFrames = 3;

// Moves shorter than this (cm on the data set's body) are the float32 rounding of the features
// a clip went through (3e-5 cm at --gain 0), not a slide: the frame is left as it is, so a clip
// the model did not change comes back as generation gave it, feet kept or not.
constexpr double kRounding = 1e-4;

glm::dvec3 horizontal(const glm::dvec3& v, const glm::dvec3& up) { return v - glm::dot(v, up) * up; }

glm::dvec3 toe_point(const Pose& pose, const Leg& leg) {
  return leg.toe_end_site ? pose.end_sites[leg.toe] : pose.joints[leg.toe];
}

// Horizontal speed of a path at each frame (forward differences, the last frame backward).
std::vector<double> horizontal_speeds(const std::vector<glm::dvec3>& path, const glm::dvec3& up, double frame_time) {
  std::vector<double> speed(path.size(), 0.0);
  if (path.size() < 2) return speed;
  for (size_t f = 0; f < path.size(); ++f) {
    const size_t a = f + 1 < path.size() ? f : f - 1;
    speed[f] = glm::length(horizontal(path[a + 1] - path[a], up)) / frame_time;
  }
  return speed;
}

struct Span {
  size_t first, last;  // inclusive
};

std::vector<Span> contact_spans(const std::vector<bool>& planted) {
  std::vector<Span> spans;
  for (size_t f = 0; f < planted.size(); ++f) {
    if (!planted[f]) continue;
    if (!spans.empty() && f - spans.back().last <= kGapFrames + 1) spans.back().last = f;
    else spans.push_back({f, f});
  }
  return spans;
}

// How much IK holds a foot at each frame (1 inside a span, easing to 0 over kEaseFrames beside
// it) and the span it holds it to (-1: none).
struct Hold {
  std::vector<double> weight;
  std::vector<int> span;
};

Hold hold_of(const std::vector<Span>& spans, size_t frames) {
  Hold h{std::vector<double>(frames, 0.0), std::vector<int>(frames, -1)};
  for (size_t s = 0; s < spans.size(); ++s) {
    const size_t from = spans[s].first >= size_t(kEaseFrames) ? spans[s].first - kEaseFrames : 0;
    const size_t to = std::min(frames - 1, spans[s].last + kEaseFrames);
    for (size_t f = from; f <= to; ++f) {
      const size_t d = f < spans[s].first ? spans[s].first - f : f > spans[s].last ? f - spans[s].last : 0;
      const double w = 0.5 * (1.0 + std::cos(std::numbers::pi * double(d) / double(kEaseFrames + 1)));
      if (w > h.weight[f]) {
        h.weight[f] = w;
        h.span[f] = int(s);
      }
    }
  }
  return h;
}

// The hip-ankle distance the knee is bent to for a target `wanted` away, the leg reaching
// `current` now (bones a and b long). Up to the start of a soft band just short of full stretch
// (kSoftReach of the leg, or the leg's own reach where that is longer) it is the target's; beyond,
// it approaches full stretch without reaching it (slope 1 at the band's start, 0 at infinity).
// A hard clamp would hold a leg whose target is out of reach straight, where the bend's slope is
// unbounded: once the target came within reach the knee snapped bent in one frame (measured: 33°
// in a frame, 11° more than the clip without feet, where the content's foot lands before the
// generated one). Starting the band no earlier than the leg's own reach leaves a straight
// generated leg straight and a target it already reaches exactly where it is.
constexpr double kSoftReach = 0.01;
double soft_reach(double wanted, double current, double a, double b) {
  const double full = a + b, start = std::clamp(std::max(current, (1 - kSoftReach) * full), std::abs(a - b), full);
  if (wanted <= start) return std::max(wanted, std::abs(a - b));
  const double band = full - start;
  if (!(band > 0)) return full;
  return full - band * std::exp(-(wanted - start) / band);
}

std::vector<Pose> poses_of(const Motion& clip) {
  std::vector<Pose> poses;
  poses.reserve(clip.frame_count);
  for (size_t f = 0; f < clip.frame_count; ++f) poses.push_back(forward_kinematics(clip.skeleton, clip.frame(f)));
  return poses;
}

// Turns joint j by the world rotation `turn` about its own position, writing its local angles
// nearest those of `near` (the frame before any change).
void turn_joint(const Skeleton& s, int j, const glm::dmat3& turn, const Pose& pose, double* frame, const double* near) {
  const Joint& joint = s.joints[j];
  const glm::dmat3 above = joint.parent < 0 ? glm::dmat3(1.0) : pose.rotations[joint.parent];
  write_local_rotation(joint, glm::transpose(above) * turn * pose.rotations[j], frame, near);
}

// The root path's change, per frame: the hips' horizontal steps that keep planted feet as still
// as the content's, and the height that keeps them as high (step 1 in foot_contact.h).
std::vector<glm::dvec3> root_shift(const std::array<std::vector<glm::dvec3>, 2>& content_toe,
                                   const std::array<std::vector<glm::dvec3>, 2>& generated_toe,
                                   const std::array<Hold, 2>& hold, const glm::dvec3& up) {
  const size_t n = content_toe[0].size();
  std::vector<glm::dvec3> shift(n, glm::dvec3(0.0));
  glm::dvec3 along(0.0);  // the horizontal change so far
  for (size_t f = 1; f < n; ++f) {
    double total = 0;
    glm::dvec3 step(0.0);
    for (int k = 0; k < 2; ++k) {
      const double w = 0.5 * (hold[k].weight[f] + hold[k].weight[f - 1]);
      if (w == 0) continue;
      step += w * horizontal((content_toe[k][f] - content_toe[k][f - 1]) - (generated_toe[k][f] - generated_toe[k][f - 1]), up);
      total += w;
    }
    along += total > 1 ? step / total : step;
    shift[f] = along;
  }
  // Height: the held feet's mean height difference where any foot is held (weighted by how held
  // each is), carried linearly across the frames where none is (held before the first and after
  // the last). Lowering the hips to the lowest foot instead, so that no knee straightens, was
  // measured: it took 7 points of content from the angles recognizer (docs/method.md).
  std::vector<double> height(n, NAN);
  for (size_t f = 0; f < n; ++f) {
    double total = 0, sum = 0;
    for (int k = 0; k < 2; ++k) {
      const double w = hold[k].weight[f];
      sum += w * glm::dot(content_toe[k][f] - generated_toe[k][f], up);
      total += w;
    }
    if (total > 0) height[f] = sum / total;
  }
  std::vector<size_t> known;
  for (size_t f = 0; f < n; ++f)
    if (!std::isnan(height[f])) known.push_back(f);
  if (known.empty()) return shift;
  for (size_t f = 0, next = 0; f < n; ++f) {
    while (next < known.size() && known[next] < f) ++next;
    double h;
    if (next == known.size()) h = height[known.back()];
    else if (known[next] == f || next == 0) h = height[known[next]];
    else {
      const size_t a = known[next - 1], b = known[next];
      h = height[a] + (height[b] - height[a]) * double(f - a) / double(b - a);
    }
    shift[f] += h * up;
  }
  return shift;
}

}  // namespace

Feet find_feet(const Motion& clip, const JointMap& map) {
  const RigPose reference = reference_pose(clip, map);
  const Pose pose = forward_kinematics(reference.pose.skeleton, reference.pose.values.data());
  Feet feet;
  feet.hips = map.joint[kHips];
  feet.up = snap_to_axis(pose.joints[map.joint[kHead]] - pose.joints[feet.hips]);
  const double leg = leg_length(pose, map);
  if (!(leg > 0)) throw std::invalid_argument("the skeleton's legs have no length: its feet cannot be found");
  feet.scale = leg / kReferenceLeg;
  const std::array<std::array<int, 4>, 2> roles{{{kUpperLegL, kLowerLegL, kFootL, kToesL},
                                                 {kUpperLegR, kLowerLegR, kFootR, kToesR}}};
  for (int k = 0; k < 2; ++k) {
    Leg& leg_joints = feet.legs[k];
    leg_joints.upper = map.joint[roles[k][0]];
    leg_joints.lower = map.joint[roles[k][1]];
    leg_joints.foot = map.joint[roles[k][2]];
    leg_joints.toe = map.joint[roles[k][3]];
    if (leg_joints.toe < 0) {
      leg_joints.toe = leg_joints.foot;
      leg_joints.toe_end_site = clip.skeleton.joints[leg_joints.foot].has_end_site;
    }
  }
  return feet;
}

std::array<std::vector<glm::dvec3>, 2> toe_paths(const Motion& clip, const Feet& feet) {
  std::array<std::vector<glm::dvec3>, 2> out;
  for (size_t f = 0; f < clip.frame_count; ++f) {
    const Pose pose = forward_kinematics(clip.skeleton, clip.frame(f));
    for (int k = 0; k < 2; ++k) out[k].push_back(toe_point(pose, feet.legs[k]));
  }
  return out;
}

Contacts planted_frames(const Motion& clip, const Feet& feet) {
  const auto paths = toe_paths(clip, feet);
  Contacts planted;
  for (int k = 0; k < 2; ++k) {
    const auto speed = horizontal_speeds(paths[k], feet.up, clip.frame_time);
    double lowest = INFINITY;
    for (const auto& p : paths[k]) lowest = std::min(lowest, glm::dot(p, feet.up));
    planted[k].resize(clip.frame_count);
    for (size_t f = 0; f < clip.frame_count; ++f)
      planted[k][f] = glm::dot(paths[k][f], feet.up) <= lowest + kPlantedHeight * feet.scale &&
                      speed[f] < kPlantedSpeed * feet.scale;
  }
  return planted;
}

double foot_skate(const Motion& clip, const Feet& feet, const Contacts& planted) {
  for (const auto& p : planted)
    if (p.size() != clip.frame_count)
      throw std::invalid_argument("foot_skate: " + std::to_string(p.size()) + " contact frames for a clip of " +
                                  std::to_string(clip.frame_count));
  const auto paths = toe_paths(clip, feet);
  double sum = 0;
  size_t count = 0;
  for (int k = 0; k < 2; ++k) {
    const auto speed = horizontal_speeds(paths[k], feet.up, clip.frame_time);
    for (size_t f = 0; f < clip.frame_count; ++f)
      if (planted[k][f]) {
        sum += speed[f];
        ++count;
      }
  }
  return count ? sum / double(count) : NAN;
}

bool place_ankle(const Skeleton& skeleton, const Leg& leg, const glm::dvec3& ankle_target, double* frame) {
  for (int j : {leg.upper, leg.lower, leg.foot})
    if (!has_full_rotation(skeleton.joints[j])) return false;
  const std::vector<double> before(frame, frame + skeleton.channel_count());
  Pose pose = forward_kinematics(skeleton, frame);
  const glm::dmat3 foot_world = pose.rotations[leg.foot];
  const glm::dvec3 hip = pose.joints[leg.upper];
  const glm::dvec3 thigh = pose.joints[leg.lower] - hip, shin = pose.joints[leg.foot] - pose.joints[leg.lower];
  const double a = glm::length(thigh), b = glm::length(shin);
  if (!(a > 0 && b > 0)) return true;  // no leg to bend
  // 1. The knee, about its own hinge (the normal of the thigh and shin): bent or straightened to
  //    the reach the target asks, within what the bones allow. A straight knee shows no hinge and
  //    stays straight.
  const glm::dvec3 hinge = glm::cross(thigh, shin);
  if (glm::length(hinge) > 1e-6 * a * b) {
    const double reach = soft_reach(glm::length(ankle_target - hip), glm::length(pose.joints[leg.foot] - hip), a, b);
    const double bend = std::atan2(glm::length(hinge), glm::dot(thigh, shin));  // 0: straight
    const double wanted = std::acos(std::clamp((reach * reach - a * a - b * b) / (2 * a * b), -1.0, 1.0));
    if (wanted != bend) {
      const glm::dmat3 turn(glm::rotate(glm::dmat4(1.0), wanted - bend, glm::normalize(hinge)));
      turn_joint(skeleton, leg.lower, turn, pose, frame, before.data());
      pose = forward_kinematics(skeleton, frame);
    }
  }
  // 2. The hip: the whole leg turned so that the ankle points at the target.
  const glm::dvec3 to_ankle = pose.joints[leg.foot] - hip, to_target = ankle_target - hip;
  if (glm::length(to_target) > 1e-12 * (a + b)) {
    turn_joint(skeleton, leg.upper, turn_between(to_ankle, to_target), pose, frame, before.data());
    pose = forward_kinematics(skeleton, frame);
  }
  // 3. The foot as it was in the world: its local rotation under the turned shin.
  const Joint& foot = skeleton.joints[leg.foot];
  write_local_rotation(foot, glm::transpose(pose.rotations[foot.parent]) * foot_world, frame, before.data());
  return true;
}

Motion keep_feet_planted(const Motion& content, const Motion& generated, const Feet& feet) {
  if (!content.skeleton.same_layout(generated.skeleton) || content.frame_count != generated.frame_count)
    throw std::invalid_argument("keep_feet_planted: the generated clip is not its content clip's skeleton and length");
  const size_t n = content.frame_count;
  const Contacts planted = planted_frames(content, feet);
  std::array<Hold, 2> hold;
  bool any = false;
  std::array<std::vector<Span>, 2> spans;
  for (int k = 0; k < 2; ++k) {
    spans[k] = contact_spans(planted[k]);
    hold[k] = hold_of(spans[k], n);
    any = any || !spans[k].empty();
  }
  if (!any) return generated;  // nothing stands on the ground: nothing to keep

  const auto content_toe = toe_paths(content, feet);
  const auto generated_toe = toe_paths(generated, feet);
  Motion out = generated;
  // 1. The root path.
  const std::vector<glm::dvec3> shift = root_shift(content_toe, generated_toe, hold, feet.up);
  for (size_t f = 0; f < n; ++f) {
    if (!(glm::length(shift[f]) > kRounding * feet.scale)) continue;
    const Pose pose = forward_kinematics(out.skeleton, out.frame(f));
    place_hips(out.skeleton, feet.hips, pose.joints[feet.hips] + shift[f], out.frame(f));
  }
  // 2. Each held foot onto the content's toe path, shifted by its span's mean horizontal offset.
  const std::vector<Pose> moved = poses_of(out);
  for (int k = 0; k < 2; ++k) {
    const Leg& leg = feet.legs[k];
    std::vector<glm::dvec3> offset(spans[k].size(), glm::dvec3(0.0));
    for (size_t s = 0; s < spans[k].size(); ++s) {
      for (size_t f = spans[k][s].first; f <= spans[k][s].last; ++f)
        offset[s] += horizontal(toe_point(moved[f], leg) - content_toe[k][f], feet.up);
      offset[s] /= double(spans[k][s].last - spans[k][s].first + 1);
    }
    // Inside a span the toe goes onto its target; beside it, the correction of the span's nearer
    // end fades out with the weight (the swinging foot is not pulled back to where it stood,
    // which would straighten its knee at once).
    auto correction = [&](size_t f, size_t s) {
      return content_toe[k][f] + offset[s] - toe_point(moved[f], leg);
    };
    for (size_t f = 0; f < n; ++f) {
      if (hold[k].span[f] < 0) continue;
      const Span& span = spans[k][hold[k].span[f]];
      const glm::dvec3 move = hold[k].weight[f] * correction(std::clamp(f, span.first, span.last), hold[k].span[f]);
      // Nothing to move (a generated clip equal to its content): the frame stays as it is.
      if (!(glm::length(move) > kRounding * feet.scale)) continue;
      place_ankle(out.skeleton, leg, moved[f].joints[leg.foot] + move, out.frame(f));
    }
  }
  return out;
}

}  // namespace emovae::motion
