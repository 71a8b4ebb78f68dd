#include "host/render/web_page.h"

#include <cmath>
#include <stdexcept>

#include "host/motion/body.h"
#include "host/motion/joint_map.h"
#include "host/motion/kinematics.h"

namespace emovae::embedded {
std::string_view web_pages(std::string_view file_name);  // cmake/EmbedText.cmake
}

namespace emovae::render {

nlohmann::json player_clip(const motion::Motion& m, const std::string& label) {
  const auto& joints = m.skeleton.joints;
  std::vector<int> end_point(joints.size(), -1);  // the point index of each joint's end site
  int points = int(joints.size());
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].has_end_site) end_point[j] = points++;
  nlohmann::json bones = nlohmann::json::array(), sides = nlohmann::json::array();
  // A reference root on the ground (the data set's joint_Root) stays behind while the body
  // travels: it is not drawn, and the camera follows the hips.
  const motion::BodyLayout body = motion::body_layout(m.skeleton);
  for (size_t j = 0; j < joints.size(); ++j) {
    sides.push_back(motion::joint_side(joints[j].name));
    if (body.bone_drawn[j]) bones.push_back({joints[j].parent, int(j)});
  }
  for (size_t j = 0; j < joints.size(); ++j)
    if (end_point[j] >= 0) {
      sides.push_back(motion::joint_side(joints[j].name));
      bones.push_back({int(j), end_point[j]});
    }
  std::vector<double> positions;
  positions.reserve(m.frame_count * size_t(points) * 3);
  auto put = [&](const glm::dvec3& p) {
    for (int k = 0; k < 3; ++k) positions.push_back(std::round(p[k] * 10) / 10);
  };
  for (size_t f = 0; f < m.frame_count; ++f) {
    const motion::Pose pose = motion::forward_kinematics(m.skeleton, m.frame(f));
    for (const auto& p : pose.joints) put(p);
    for (size_t j = 0; j < joints.size(); ++j)
      if (end_point[j] >= 0) put(pose.end_sites[j]);
  }
  return {{"label", label}, {"frame_time", m.frame_time}, {"frames", m.frame_count}, {"bones", bones},
          {"sides", sides},  {"centre", body.centre},      {"hidden", body.reference_root}, {"points", positions}};
}

std::string fill_page(const std::string& name, const std::vector<std::pair<std::string, std::string>>& values) {
  std::string page(embedded::web_pages(name + ".html"));
  auto replace_all = [&](const std::string& key, const std::string& value) {
    const std::string marker = "@" + key + "@";
    for (size_t at = page.find(marker); at != std::string::npos; at = page.find(marker, at + value.size()))
      page.replace(at, marker.size(), value);
  };
  replace_all("PLAYER", std::string(embedded::web_pages("player.js")));
  for (const auto& [key, value] : values) replace_all(key, value);
  for (size_t at = page.find('@'); at != std::string::npos; at = page.find('@', at + 1)) {
    const size_t end = page.find('@', at + 1);
    if (end != std::string::npos && end - at > 1 && end - at < 20 &&
        page.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ_", at + 1) == end)
      throw std::logic_error(name + ".html: marker " + page.substr(at, end - at + 1) + " was not filled");
  }
  return page;
}

std::string html_escaped(const std::string& s) {
  std::string out;
  for (char c : s)
    out += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : c == '"' ? "&quot;" : std::string(1, c);
  return out;
}

std::string script_json(const nlohmann::json& value) {
  // "</" inside a script element would end it: JSON never needs the slash escaped, so escape it.
  std::string json = value.dump();
  for (size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at)) json.replace(at, 2, "<\\/");
  return json;
}

std::string view_page(const std::vector<PageClip>& clips, const std::string& title, int size, bool overlay) {
  if (clips.empty()) throw std::invalid_argument("a view needs at least one clip");
  if (overlay && clips.size() < 2) throw std::invalid_argument("an overlay needs the content clip and at least one other");
  nlohmann::json data = nlohmann::json::array();
  for (const auto& c : clips)
    if (c.motion->frame_count == 0) throw std::invalid_argument(c.label + ": the clip has no frames");
  const nlohmann::json under = overlay ? player_clip(*clips[0].motion, clips[0].label) : nlohmann::json();
  for (size_t i = overlay ? 1 : 0; i < clips.size(); ++i) {
    data.push_back(player_clip(*clips[i].motion, clips[i].label));
    if (overlay) {
      if (!clips[0].motion->skeleton.same_layout(clips[i].motion->skeleton))
        throw std::invalid_argument(clips[i].label + ": another skeleton than " + clips[0].label + "'s: it cannot be overlaid");
      data.back()["under"] = under;
      data.back()["label"] = clips[i].label + " over " + clips[0].label + " (faint)";
    }
  }
  return fill_page("view", {{"TITLE", html_escaped(title)}, {"DATA", script_json(data)}, {"SIZE", std::to_string(size)}});
}

}  // namespace emovae::render
