#pragma once
// Skeleton contact sheets: clips at a few times, a side view and a front view per time. Y is up
// (as in the data set); the side view looks along +X (Z to the right), the front view along -Z
// (X to the right). Each pose is drawn around its hips' ground position, and the sheet is
// cropped to the body: one scale for every panel, the largest at which every drawn pose fits.
// A reference root (motion/body.h) is neither drawn nor counted in the crop.
//
// - render_contact_sheet: one row per clip.
// - render_change_sheet: a generated clip drawn over its content clip (the content faint),
//   beneath, a strip of how much each body part's joint angles changed at every frame, and,
//   where the joint map finds the legs, the feet's paths on the ground seen from above (the
//   content's faint), the frames where the content plants a foot marked, with both clips' skate
//   (motion/foot_contact.h): a planted foot that slides draws a streak where it should draw a print.
#include <filesystem>
#include <string>
#include <vector>

#include "host/motion/bvh.h"

namespace emovae::render {

struct SheetClip {
  std::string label;
  const motion::Motion* motion;
};

struct SheetOptions {
  int frames = 8;       // poses per clip
  double every = 0.5;   // seconds between poses
  double start = 0.0;   // time of the first pose
  int panel = 150;      // width of a view in pixels (its height is 4/3 of it)
};

// Written as PNG or SVG by `out`'s extension.
void render_contact_sheet(const std::vector<SheetClip>& clips, const SheetOptions& options,
                          const std::filesystem::path& out);

// Per body part (motion::body_parts of the content's skeleton) and frame, the mean absolute
// change of its rotation channels from `content` to `changed`, in degrees, taken on the circle;
// over the frames both clips have. The clips must share their skeleton's layout.
struct PartChanges {
  std::vector<std::string> parts;
  std::vector<std::vector<double>> degrees;  // [part][frame]
};
PartChanges part_changes(const motion::Motion& content, const motion::Motion& changed);

void render_change_sheet(const SheetClip& content, const SheetClip& generated, const SheetOptions& options,
                         const std::filesystem::path& out);

}  // namespace emovae::render
