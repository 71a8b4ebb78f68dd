#include "host/render/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "host/motion/kinematics.h"
#include "host/render/figure.h"

namespace emovae::render {

void render_contact_sheet(const std::vector<SheetClip>& clips, const SheetOptions& o, const std::filesystem::path& out) {
  if (clips.empty()) throw std::invalid_argument("a contact sheet needs at least one clip");
  if (o.frames < 1 || o.frames > 64) throw std::invalid_argument("--frames must lie in 1..64");
  if (!(o.every >= 0)) throw std::invalid_argument("--every must not be negative");
  // Poses relative to the root's ground position, and one extent for every panel.
  struct Drawn {
    std::vector<motion::Pose> poses;
    std::vector<double> times;
  };
  std::vector<Drawn> drawn(clips.size());
  double extent = 1e-6, top = -1e30, bottom = 1e30;
  for (size_t c = 0; c < clips.size(); ++c) {
    const motion::Motion& m = *clips[c].motion;
    if (m.frame_count == 0) throw std::invalid_argument(clips[c].label + ": the clip has no frames");
    for (int k = 0; k < o.frames; ++k) {
      double t = o.start + k * o.every;
      size_t f = std::min(m.frame_count - 1, size_t(std::lround(t / m.frame_time)));
      motion::Pose pose = motion::forward_kinematics(m.skeleton, m.frame(f));
      glm::dvec3 root = pose.joints[0];
      for (auto* points : {&pose.joints, &pose.end_sites})
        for (auto& p : *points) {
          p.x -= root.x;
          p.z -= root.z;
          extent = std::max({extent, std::abs(p.x), std::abs(p.z)});
          top = std::max(top, p.y);
          bottom = std::min(bottom, p.y);
        }
      drawn[c].poses.push_back(pose);
      drawn[c].times.push_back(double(f) * m.frame_time);
    }
  }
  const double span = std::max(2 * extent, top - bottom) * 1.1;
  const int label_h = 22, cell_w = 2 * o.panel + 10, row_h = o.panel + 2 * label_h;
  Figure canvas(cell_w * o.frames + 20, int(clips.size()) * row_h + 10);
  for (size_t c = 0; c < clips.size(); ++c) {
    const int y0 = 5 + int(c) * row_h;
    canvas.text(10, y0 + 16, clips[c].label, 13, {0, 0, 0}, Align::Left, true);
    const motion::Skeleton& s = clips[c].motion->skeleton;
    for (int k = 0; k < o.frames; ++k) {
      const int x0 = 10 + k * cell_w, py = y0 + label_h;
      char caption[64];
      std::snprintf(caption, sizeof caption, "t=%.2fs  side | front", drawn[c].times[k]);
      canvas.text(x0 + 4, py + o.panel + 14, caption, 10, {90, 90, 90});
      for (int view = 0; view < 2; ++view) {
        const int px = x0 + view * (o.panel + 4);
        canvas.rect(px, py, o.panel, o.panel, {244, 244, 248});
        auto to_screen = [&](const glm::dvec3& p, double& sx, double& sy) {
          double h = view == 0 ? p.z : p.x;
          sx = px + o.panel / 2.0 + h / span * o.panel;
          sy = py + o.panel * 0.95 - (p.y - bottom) / span * o.panel;
        };
        const motion::Pose& pose = drawn[c].poses[k];
        for (size_t j = 0; j < s.joints.size(); ++j) {
          double ax, ay, bx, by;
          const Rgb bone = s.joints[j].name.find("_L") != std::string::npos   ? Rgb{31, 119, 180}
                           : s.joints[j].name.find("_R") != std::string::npos ? Rgb{214, 39, 40}
                                                                              : Rgb{40, 40, 40};
          if (s.joints[j].parent >= 0) {
            to_screen(pose.joints[s.joints[j].parent], ax, ay);
            to_screen(pose.joints[j], bx, by);
            canvas.line(ax, ay, bx, by, bone, 2.5f);
          }
          if (s.joints[j].has_end_site) {
            to_screen(pose.joints[j], ax, ay);
            to_screen(pose.end_sites[j], bx, by);
            canvas.line(ax, ay, bx, by, bone, 2.5f);
          }
          to_screen(pose.joints[j], ax, ay);
          canvas.circle(ax, ay, 2.0, {0, 0, 0});
        }
      }
    }
  }
  canvas.save(out);
}

}  // namespace emovae::render
