#pragma once
// Pages that play clips as animated skeletons in a browser: one self-contained HTML file (no
// network, no external script or font), with the joint positions computed here by forward
// kinematics and embedded as data, and the player's script (web/player.js) embedded too.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/motion/bvh.h"

namespace emovae::render {

struct PageClip {
  std::string label;
  const motion::Motion* motion;
};

// The player's data of one clip: its bones, the side of each point (-1 left, 1 right, 0 middle,
// from the joint names' _L / _R), the point the camera follows (the hips), a point not drawn
// (a reference root on the ground, or -1), and every frame's point positions in centimetres
// (joints, then end sites), rounded to a millimetre.
nlohmann::json player_clip(const motion::Motion& motion, const std::string& label);

// emovae view: the clips side by side, `size` pixels square each, one set of controls. With
// `overlay`, the first clip (the content) is drawn faint under each of the others instead.
std::string view_page(const std::vector<PageClip>& clips, const std::string& title, int size = 360, bool overlay = false);

// A JSON value as the text of a script element ("</" escaped, which JSON allows).
std::string script_json(const nlohmann::json& value);
// Text for HTML element content or an attribute value.
std::string html_escaped(const std::string& text);

// A page of the embedded web files (`name`.html) with @KEY@ markers replaced, the player's
// script as @PLAYER@; a marker left unreplaced is an error.
std::string fill_page(const std::string& name, const std::vector<std::pair<std::string, std::string>>& values);

}  // namespace emovae::render
