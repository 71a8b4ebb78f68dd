#include "host/data/styles.h"

#include <algorithm>
#include <stdexcept>

namespace emovae::data {

bool are_paper_styles(const StyleNames& names) { return names == paper_styles(); }

std::vector<std::string> styled(const StyleNames& names) {
  return names.empty() ? std::vector<std::string>{} : std::vector<std::string>(names.begin() + 1, names.end());
}

int style_position(const StyleNames& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : int(it - names.begin());
}

std::string styled_list(const StyleNames& names) {
  std::string all;
  for (const auto& n : styled(names)) all += (all.empty() ? "" : ", ") + n;
  return all;
}

uint32_t style_index(const StyleNames& names, const std::string& name) {
  const int at = style_position(names, name);
  if (at < 0)
    throw std::invalid_argument("unknown style '" + name + "': the model is conditioned on " + styled_list(names) +
                                (names.empty() ? "" : " (neutral: " + names[0] + ")"));
  return uint32_t(at);
}

std::string target_word(const StyleNames& names) { return are_paper_styles(names) ? "emotion" : "style"; }

std::string takes_words(const StyleNames& names) { return are_paper_styles(names) ? "emotional takes" : "styled takes"; }

}  // namespace emovae::data
