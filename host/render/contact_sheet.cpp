#include "host/render/contact_sheet.h"

#include <algorithm>
#include <array>
#include <optional>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "host/motion/body.h"
#include "host/motion/foot_contact.h"
#include "host/motion/joint_map.h"
#include "host/motion/kinematics.h"
#include "host/render/figure.h"

namespace emovae::render {
namespace {

void check_options(const SheetOptions& o) {
  if (o.frames < 1 || o.frames > 64) throw std::invalid_argument("--frames must lie in 1..64");
  if (!(o.every >= 0)) throw std::invalid_argument("--every must not be negative");
  if (!(o.start >= 0)) throw std::invalid_argument("--start must not be negative");
}

// A clip's poses at the sheet's times, relative to the hips' ground position.
struct Posed {
  const motion::Motion* motion;
  motion::BodyLayout body;
  std::vector<motion::Pose> poses;
  std::vector<double> times;
};

Posed posed(const SheetClip& clip, const SheetOptions& o) {
  const motion::Motion& m = *clip.motion;
  if (m.frame_count == 0) throw std::invalid_argument(clip.label + ": the clip has no frames");
  Posed p{&m, motion::body_layout(m.skeleton), {}, {}};
  for (int k = 0; k < o.frames; ++k) {
    const double t = o.start + k * o.every;
    const size_t f = std::min(m.frame_count - 1, size_t(std::lround(t / m.frame_time)));
    motion::Pose pose = motion::forward_kinematics(m.skeleton, m.frame(f));
    const glm::dvec3 centre = pose.joints[p.body.centre];
    for (auto* points : {&pose.joints, &pose.end_sites})
      for (auto& q : *points) {
        q.x -= centre.x;
        q.z -= centre.z;
      }
    p.poses.push_back(std::move(pose));
    p.times.push_back(double(f) * m.frame_time);
  }
  return p;
}

// The drawn points of a pose: every joint and end site but the reference root.
template <class Visit>
void each_drawn_point(const Posed& p, const motion::Pose& pose, Visit visit) {
  for (size_t j = 0; j < pose.joints.size(); ++j) {
    if (int(j) == p.body.reference_root) continue;
    visit(pose.joints[j]);
    if (p.motion->skeleton.joints[j].has_end_site) visit(pose.end_sites[j]);
  }
}

// One projection for every panel of a sheet: the body's extent over all drawn poses, both views.
struct Crop {
  double scale = 1, centre_h[2] = {0, 0}, bottom = 0;
  int width = 150, height = 200;
  // The screen point of q in the view (0 side, 1 front) whose panel's top left is (x0, y0).
  std::pair<double, double> screen(const glm::dvec3& q, int view, double x0, double y0) const {
    const double h = view == 0 ? q.z : q.x;
    return {x0 + width / 2.0 + (h - centre_h[view]) * scale, y0 + height * 0.96 - (q.y - bottom) * scale};
  }
};

Crop crop(const std::vector<const Posed*>& clips, const SheetOptions& o) {
  double low[2] = {1e30, 1e30}, high[2] = {-1e30, -1e30}, top = -1e30, bottom = 1e30;
  for (const Posed* p : clips)
    for (const auto& pose : p->poses)
      each_drawn_point(*p, pose, [&](const glm::dvec3& q) {
        for (int v = 0; v < 2; ++v) {
          const double h = v == 0 ? q.z : q.x;
          low[v] = std::min(low[v], h);
          high[v] = std::max(high[v], h);
        }
        top = std::max(top, q.y);
        bottom = std::min(bottom, q.y);
      });
  Crop c;
  c.width = o.panel;
  c.height = o.panel * 4 / 3;
  const double wide = std::max({high[0] - low[0], high[1] - low[1], 1e-6}), tall = std::max(top - bottom, 1e-6);
  c.scale = std::min(c.width * 0.92 / wide, c.height * 0.92 / tall);
  for (int v = 0; v < 2; ++v) c.centre_h[v] = (low[v] + high[v]) / 2;
  c.bottom = bottom;
  return c;
}

Rgb bone_color(const std::string& joint, bool faint) {
  const int side = motion::joint_side(joint);
  const Rgb strong = side < 0 ? Rgb{31, 119, 180} : side > 0 ? Rgb{214, 39, 40} : Rgb{40, 40, 40};
  if (!faint) return strong;
  // Mixed 70% with the panel's background: seen, but under the other clip.
  auto mix = [](uint8_t a, uint8_t b) { return uint8_t(std::lround(0.3 * a + 0.7 * b)); };
  return {mix(strong.r, 244), mix(strong.g, 244), mix(strong.b, 248)};
}

void draw_pose(Figure& canvas, const Posed& p, size_t k, const Crop& c, int view, double x0, double y0, bool faint) {
  const motion::Skeleton& s = p.motion->skeleton;
  const motion::Pose& pose = p.poses[k];
  const double thickness = faint ? 4.0 : 2.2;
  for (size_t j = 0; j < s.joints.size(); ++j) {
    const Rgb bone = bone_color(s.joints[j].name, faint);
    if (p.body.bone_drawn[j]) {
      auto [ax, ay] = c.screen(pose.joints[s.joints[j].parent], view, x0, y0);
      auto [bx, by] = c.screen(pose.joints[j], view, x0, y0);
      canvas.line(ax, ay, bx, by, bone, thickness);
    }
    if (s.joints[j].has_end_site && int(j) != p.body.reference_root) {
      auto [ax, ay] = c.screen(pose.joints[j], view, x0, y0);
      auto [bx, by] = c.screen(pose.end_sites[j], view, x0, y0);
      canvas.line(ax, ay, bx, by, bone, thickness);
    }
  }
  if (faint) return;
  each_drawn_point(p, pose, [&](const glm::dvec3& q) {
    auto [x, y] = c.screen(q, view, x0, y0);
    canvas.circle(x, y, 1.8, {0, 0, 0});
  });
}

// The two views of one time, the panels' background and the ground line.
void draw_panels(Figure& canvas, const Crop& c, double x0, double y0, const std::vector<std::pair<const Posed*, bool>>& layers,
                 size_t k) {
  for (int view = 0; view < 2; ++view) {
    const double px = x0 + view * (c.width + 4);
    canvas.rect(px, y0, c.width, c.height, {244, 244, 248});
    const double ground = y0 + c.height * 0.96;
    canvas.line(px + 4, ground, px + c.width - 4, ground, {200, 200, 212}, 1.0);
    for (const auto& [p, faint] : layers) draw_pose(canvas, *p, k, c, view, px, y0, faint);
  }
}

// The feet of a skeleton, where its joint map finds them.
std::optional<motion::Feet> feet_of(const motion::Motion& m) {
  try {
    return motion::find_feet(m, motion::find_joint_map(m.skeleton, "the clip"));
  } catch (const std::exception&) {
    return std::nullopt;  // no legs to follow: no panel
  }
}

constexpr int kFeetPanelHeight = 190;

// The toes' paths on the ground seen from above, the content's faint, in the box (x0, y0, w, h):
// each clip's path per foot, and its toe at every frame where the content has that foot planted.
void draw_feet_from_above(Figure& canvas, const motion::Motion& content, const motion::Motion& generated,
                          const motion::Feet& feet, double x0, double y0, double w, double h) {
  const auto planted = motion::planted_frames(content, feet);
  const std::array<std::array<std::vector<glm::dvec3>, 2>, 2> paths{motion::toe_paths(content, feet),
                                                                     motion::toe_paths(generated, feet)};
  // The ground's two axes: those that are not up, the one the clips travel most along drawn across.
  int up = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(feet.up[a]) > std::abs(feet.up[up])) up = a;
  int across = (up + 1) % 3, down = (up + 2) % 3;
  double low[3] = {1e30, 1e30, 1e30}, high[3] = {-1e30, -1e30, -1e30};
  for (const auto& clip : paths)
    for (const auto& foot : clip)
      for (const auto& p : foot)
        for (int a = 0; a < 3; ++a) low[a] = std::min(low[a], p[a]), high[a] = std::max(high[a], p[a]);
  if (high[down] - low[down] > high[across] - low[across]) std::swap(across, down);
  const double scale = std::min((w - 20) / std::max(high[across] - low[across], 1e-6), (h - 20) / std::max(high[down] - low[down], 1e-6));
  auto screen = [&](const glm::dvec3& p) {
    return std::pair{x0 + w / 2 + (p[across] - (low[across] + high[across]) / 2) * scale,
                     y0 + h / 2 + (p[down] - (low[down] + high[down]) / 2) * scale};
  };
  canvas.rect(x0, y0, w, h, {244, 244, 248});
  for (int clip = 0; clip < 2; ++clip)
    for (int k = 0; k < 2; ++k) {
      const std::string side = k == 0 ? "Left" : "Right";  // the bone colours: left blue, right red
      const Rgb colour = bone_color(side, clip == 0);
      std::vector<std::pair<double, double>> line;
      for (const auto& p : paths[clip][k]) line.push_back(screen(p));
      canvas.polyline(line, colour, clip == 0 ? 3.0 : 1.2);
      for (size_t f = 0; f < planted[k].size(); ++f)
        if (planted[k][f]) {
          const auto [x, y] = screen(paths[clip][k][f]);
          canvas.circle(x, y, clip == 0 ? 3.2 : 1.6, clip == 0 ? colour : Rgb{0, 0, 0});
        }
    }
}

// The step between a tick list's values, for their labels' decimals.
double tick_step(const std::vector<double>& ticks) { return ticks.size() > 1 ? ticks[1] - ticks[0] : 1; }

double wrapped_degrees(double a, double b) {
  double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180 ? 360 - d : d;
}

}  // namespace

void render_contact_sheet(const std::vector<SheetClip>& clips, const SheetOptions& o, const std::filesystem::path& out) {
  if (clips.empty()) throw std::invalid_argument("a contact sheet needs at least one clip");
  check_options(o);
  std::vector<Posed> drawn;
  for (const auto& clip : clips) drawn.push_back(posed(clip, o));
  std::vector<const Posed*> all;
  for (const auto& d : drawn) all.push_back(&d);
  const Crop c = crop(all, o);
  const int label_h = 22, cell_w = 2 * c.width + 10, row_h = c.height + 2 * label_h;
  Figure canvas(cell_w * o.frames + 20, int(clips.size()) * row_h + 10);
  for (size_t r = 0; r < clips.size(); ++r) {
    const int y0 = 5 + int(r) * row_h;
    canvas.text(10, y0 + 16, clips[r].label, 13, {0, 0, 0}, Align::Left, true);
    for (int k = 0; k < o.frames; ++k) {
      const int x0 = 10 + k * cell_w, py = y0 + label_h;
      char caption[64];
      std::snprintf(caption, sizeof caption, "t=%.2fs  side | front", drawn[r].times[k]);
      canvas.text(x0 + 4, py + c.height + 14, caption, 10, {90, 90, 90});
      draw_panels(canvas, c, x0, py, {{&drawn[r], false}}, size_t(k));
    }
  }
  canvas.save(out);
}

PartChanges part_changes(const motion::Motion& content, const motion::Motion& changed) {
  if (!content.skeleton.same_layout(changed.skeleton))
    throw std::invalid_argument("the clips' skeletons differ: their joint angles cannot be compared");
  PartChanges out;
  const size_t frames = std::min(content.frame_count, changed.frame_count);
  for (const motion::BodyPart& part : motion::body_parts(content.skeleton)) {
    std::vector<size_t> columns;
    for (int j : part.joints) {
      const motion::Joint& joint = content.skeleton.joints[j];
      for (size_t c = 0; c < joint.channels.size(); ++c)
        if (motion::is_rotation(joint.channels[c])) columns.push_back(joint.first_channel + c);
    }
    std::vector<double> per_frame(frames, 0.0);
    for (size_t f = 0; f < frames; ++f) {
      for (size_t col : columns) per_frame[f] += wrapped_degrees(content.frame(f)[col], changed.frame(f)[col]);
      per_frame[f] /= double(columns.size());
    }
    out.parts.push_back(part.name);
    out.degrees.push_back(std::move(per_frame));
  }
  return out;
}

void render_change_sheet(const SheetClip& content, const SheetClip& generated, const SheetOptions& o,
                         const std::filesystem::path& out) {
  check_options(o);
  const Posed base = posed(content, o), over = posed(generated, o);
  const Crop c = crop({&base, &over}, o);
  const PartChanges change = part_changes(*content.motion, *generated.motion);
  const int cell_w = 2 * c.width + 10, width = cell_w * o.frames + 20;
  const int title_h = 44, strip_row = 16, strip_top = title_h + c.height + 40;
  const int strip_left = 90, strip_w = width - strip_left - 20;
  const int strip_h = strip_row * int(change.parts.size());
  const auto feet = content.motion->skeleton.same_layout(generated.motion->skeleton) &&
                            content.motion->frame_count == generated.motion->frame_count
                        ? feet_of(*content.motion)
                        : std::nullopt;
  const int feet_top = strip_top + strip_h + 84;
  Figure canvas(width, feet ? feet_top + kFeetPanelHeight + 10 : strip_top + strip_h + 62);
  canvas.text(10, 18, generated.label, 13, {0, 0, 0}, Align::Left, true);
  canvas.text(10, 36, "drawn over " + content.label + " (faint); left side blue, right side red", 11, {80, 80, 80});
  for (int k = 0; k < o.frames; ++k) {
    const int x0 = 10 + k * cell_w;
    char caption[64];
    std::snprintf(caption, sizeof caption, "t=%.2fs  side | front", over.times[k]);
    canvas.text(x0 + 4, title_h + c.height + 14, caption, 10, {90, 90, 90});
    draw_panels(canvas, c, x0, title_h, {{&base, true}, {&over, false}}, size_t(k));
  }
  // The strip: one row per body part, one column per frame, darker where it changed more; the
  // colour scale's top is a round number of degrees at or above the largest change.
  const size_t frames = change.degrees.empty() ? 0 : change.degrees[0].size();
  double largest = 1;
  for (const auto& row : change.degrees)
    for (double d : row) largest = std::max(largest, d);
  const auto ticks = nice_ticks(0, largest, 4);
  const double top_degrees = std::max(largest, ticks.back());
  auto shade = [&](double d) {
    const double t = std::clamp(d / top_degrees, 0.0, 1.0);
    return Rgb{uint8_t(std::lround(255 - t * (255 - 140))), uint8_t(std::lround(255 - t * 255)), uint8_t(std::lround(255 - t * 235))};
  };
  canvas.text(10, strip_top - 8, "joint-angle change from the content clip, per body part (degrees)", 11, {0, 0, 0}, Align::Left, true);
  const double frame_w = frames ? double(strip_w) / double(frames) : 0;
  for (size_t p = 0; p < change.parts.size(); ++p) {
    const double y = strip_top + double(p) * strip_row;
    canvas.text(strip_left - 6, y + strip_row - 4, change.parts[p], 10, {40, 40, 40}, Align::Right);
    for (size_t f = 0; f < frames; ++f)
      canvas.rect(strip_left + double(f) * frame_w, y, frame_w + 0.6, strip_row - 1, shade(change.degrees[p][f]));
  }
  // The panels' times on the strip, and a time axis.
  const double seconds = double(frames) * generated.motion->frame_time;
  for (int k = 0; k < o.frames && frames; ++k) {
    const double x = strip_left + over.times[k] / seconds * strip_w;
    canvas.line(x, strip_top - 2, x, strip_top + strip_h + 2, {60, 60, 60}, 0.8, true);
  }
  const double axis_y = strip_top + strip_h + 14;
  const auto time_ticks = nice_ticks(0, seconds, 8);
  for (double t : time_ticks) {
    if (t > seconds) continue;
    const double x = strip_left + t / seconds * strip_w;
    canvas.line(x, strip_top + strip_h, x, strip_top + strip_h + 4, {90, 90, 90});
    canvas.text(x, axis_y, tick_label(t, tick_step(time_ticks)) + " s", 9, {90, 90, 90}, Align::Centre);
  }
  // The colour scale.
  const double scale_x = strip_left, scale_y = axis_y + 12, scale_w = 200;
  for (int i = 0; i < 100; ++i)
    canvas.rect(scale_x + i * scale_w / 100, scale_y, scale_w / 100 + 0.6, 10, shade(top_degrees * i / 99.0));
  for (double d : ticks)
    if (d <= top_degrees)
      canvas.text(scale_x + d / top_degrees * scale_w, scale_y + 22, tick_label(d, tick_step(ticks)), 9, {60, 60, 60},
                  Align::Centre);
  char mean_text[96];
  double total = 0;
  size_t count = 0;
  for (const auto& row : change.degrees)
    for (double d : row) total += d, ++count;
  std::snprintf(mean_text, sizeof mean_text, "degrees; mean over the parts and frames: %.1f", count ? total / double(count) : 0.0);
  canvas.text(scale_x + scale_w + 16, scale_y + 9, mean_text, 10, {60, 60, 60});
  if (feet) {
    const auto planted = motion::planted_frames(*content.motion, *feet);
    char caption[200];
    std::snprintf(caption, sizeof caption,
                  "the toes' paths on the ground, seen from above (content faint); dots: frames where the content plants "
                  "the foot; skate %.1f cm/s, the content's %.1f",
                  motion::foot_skate(*generated.motion, *feet, planted), motion::foot_skate(*content.motion, *feet, planted));
    canvas.text(10, feet_top - 8, caption, 11, {0, 0, 0}, Align::Left, true);
    draw_feet_from_above(canvas, *content.motion, *generated.motion, *feet, 10, feet_top, width - 20, kFeetPanelHeight);
  }
  canvas.save(out);
}

}  // namespace emovae::render
