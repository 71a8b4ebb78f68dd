#pragma once
// The figure of the paper: each clip a row, the skeleton at a few times, a side view and a front
// view per time, labelled with the clip's name and the time. Y is up (as in the data set);
// the side view looks along +X (Z to the right), the front view along -Z (X to the right).
// Each pose is drawn around its root's ground position, at one scale for the whole sheet.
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
  int panel = 150;      // pixels per view
};

// Written as PNG or SVG by `out`'s extension.
void render_contact_sheet(const std::vector<SheetClip>& clips, const SheetOptions& options,
                          const std::filesystem::path& out);

}  // namespace emovae::render
