#pragma once
// Feet on the ground (docs/method.md, "Feet on the ground"): which frames of a clip have a
// planted foot, how fast a planted foot slides (skate), and a generated clip whose feet stay
// where its content clip's were planted.
//
// A foot is planted in a frame where its toe is within 4 cm of the lowest height that toe
// reaches in the clip and moves slower than 20 cm/s horizontally; skate is a clip's mean
// horizontal toe speed over the planted frames (of its content clip, for a generated one). The
// thresholds are the data set's body's (a leg of kReferenceLeg cm, hip to ankle); another body's
// scale with its leg, so a rig in metres or inches is judged alike.
//
// keep_feet_planted moves a generated clip (made on its content clip's root path) in two steps:
// 1. the root path follows the generated legs: wherever the content has a planted foot, the
//    hips' horizontal step is the one that keeps that foot as still in the generated pose as it
//    is in the content (weighted by how planted each foot is where both are), the content's own
//    step where none is; their height moves by how far the planted feet are above or below the
//    content's (a lowered stance lowers the hips), carried across the frames with no contact;
// 2. during each planted span, two-bone IK on the leg (place_ankle: hip, knee, ankle, the knee
//    about its own hinge) puts the toe where the content's toe is, shifted by the span's mean
//    offset of the generated toe, the foot's own world orientation kept; over kEaseFrames frames
//    before and after a span the foot eases toward the span's first and last place.
// A generated clip equal to its content comes back unchanged; one whose content has no planted
// frame (a jump's flight) too.
#include <array>
#include <vector>

#include <glm/vec3.hpp>

#include "host/motion/bvh.h"
#include "host/motion/joint_map.h"

namespace emovae::motion {

constexpr double kReferenceLeg = 80.07;  // cm: Bandai-Namco's leg, hip to knee to ankle
constexpr double kPlantedHeight = 4.0;   // cm above the toe's lowest in the clip
constexpr double kPlantedSpeed = 20.0;   // cm/s, horizontally
constexpr int kEaseFrames = 4;           // frames over which IK eases in before a span and out after it

// One leg's joints. The toe point is the toe joint where the rig has one, else the foot's end
// site where it has one (toe_end_site), else the foot joint itself.
struct Leg {
  int upper = -1, lower = -1, foot = -1;
  int toe = -1;
  bool toe_end_site = false;
};

struct Feet {
  int hips = -1;
  std::array<Leg, 2> legs;  // left, right
  glm::dvec3 up{0, 1, 0};   // the world's up axis (from the head above the hips)
  double scale = 1.0;       // the body's leg over kReferenceLeg: the thresholds scale by it
};

// The feet of a clip's skeleton through its joint map; the up axis and leg length from the
// clip's reference pose (retarget.h's reference_pose). Throws std::invalid_argument where the
// legs have no length.
Feet find_feet(const Motion& clip, const JointMap& map);

// Each foot's toe point, [foot][frame], in world coordinates.
std::array<std::vector<glm::dvec3>, 2> toe_paths(const Motion& clip, const Feet& feet);

// Whether each foot is planted, [foot][frame].
using Contacts = std::array<std::vector<bool>, 2>;
Contacts planted_frames(const Motion& clip, const Feet& feet);

// The mean horizontal speed of the toes over the frames `planted` marks (units of the clip per
// second: centimetres on the data set), both feet together; NaN where none is marked.
double foot_skate(const Motion& clip, const Feet& feet, const Contacts& planted);

// Two-bone IK on one leg of `frame`: the knee bent or straightened about its own hinge (the
// normal of thigh and shin, so a knee that is a hinge stays one) until the hip-ankle distance is
// the target's, within what the bones' lengths allow, then the hip turned so the ankle points at
// `ankle_target`; the foot keeps its world orientation. A target out of reach straightens the leg
// toward it, approaching full stretch smoothly (the last 1% of the leg's reach is a soft band,
// so the knee never snaps between straight and bent); a straight knee shows no hinge and stays
// straight. False (the frame unchanged) where a joint of the leg cannot take any rotation
// (has_full_rotation).
bool place_ankle(const Skeleton& skeleton, const Leg& leg, const glm::dvec3& ankle_target, double* frame);

// `generated` (on content's skeleton, frame for frame, made on content's root path) with its
// root path and legs moved so that the feet stay where content's are planted (above).
Motion keep_feet_planted(const Motion& content, const Motion& generated, const Feet& feet);

}  // namespace emovae::motion
