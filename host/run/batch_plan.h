#pragma once
// Batch plans for `emovae generate --batch-plan plan.csv`: a header naming the columns content
// and style, optionally emotion, alpha and out; one pair per line. Without a style column (or
// with its field empty) a row takes the style the model stores for its emotion. Relative paths are relative
// to `clips_dir` where given (--clips-dir), else to the CSV's folder; empty fields take the
// command's --emotion and --alpha; errors name the file, the line and the field.
#include <filesystem>
#include <string>
#include <vector>

#include "host/run/generation.h"

namespace emovae::run {

// `styles`: the model's (ModelConfig::styles), whose index each job's label becomes.
std::vector<GenerationJob> read_batch_plan(const std::filesystem::path& path, const std::filesystem::path& out_dir,
                                           float default_alpha, const std::string& default_emotion,
                                           const data::StyleNames& styles, const std::filesystem::path& clips_dir = {});

// The style clip's label as an index of `styles`: `given` if not empty, else from its data set
// file name; `where` prefixes the error, which names the model's styles.
uint32_t style_emotion(const std::string& path, const std::string& given, const std::string& where,
                       const data::StyleNames& styles);

}  // namespace emovae::run
