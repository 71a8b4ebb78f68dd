#pragma once
// The labels a style model is conditioned on, in the order of its one-hot input: the neutral
// style first (the content clips' label, `normal` in both Bandai-Namco data sets), then the
// styles a style clip brings (the paper's four emotions on Bandai-Namco-1, any set of a data
// set's styles elsewhere). A model stores its own (model::ModelConfig::styles).
#include <cstdint>
#include <string>
#include <vector>

namespace emovae::data {

using StyleNames = std::vector<std::string>;  // [0]: the neutral style

// normal, angry, happy, sad, tired (data/emotions.txt, read by labels.cpp): the paper's labels.
const StyleNames& paper_styles();
bool are_paper_styles(const StyleNames& names);
// The styles a style clip brings: every label but the neutral one.
std::vector<std::string> styled(const StyleNames& names);
// Position of a label, -1 when it is not one of them.
int style_position(const StyleNames& names, const std::string& name);
// Position of a label; throws std::invalid_argument naming it and listing the labels.
uint32_t style_index(const StyleNames& names, const std::string& name);
// "angry, happy, sad, tired": the styled labels, for messages.
std::string styled_list(const StyleNames& names);
// What the tables call a target: "emotion" for the paper's labels, "style" for any other.
std::string target_word(const StyleNames& names);
// What they call the real takes in the styles: "emotional takes" for the paper's labels, else "styled takes".
std::string takes_words(const StyleNames& names);

}  // namespace emovae::data
