#pragma once
// report.html of emovae study and emovae sweep: the report's tables and pictures, and a player
// of what a model does where it matters most, the contents without any emotional take (kick,
// punch, respond, slash in Bandai-Namco-1), each generated in every emotion.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "host/model/vae.h"
#include "host/motion/dataset.h"
#include "host/render/report_page.h"

namespace emovae::eval {

// `model` generates up to `contents` contents with no emotional take (those of the paper's table
// workload first), each with the style of the
// first walk (else the first clip) of each emotion; written with the tables of `markdown` and
// the `pictures` into `out`. `gain`: as run::GenerationSettings (unset: the model's own).
void write_report_html(const std::filesystem::path& out, const std::string& title, const std::string& markdown,
                       const std::vector<render::ReportPicture>& pictures, model::Model& model, const std::string& skeleton,
                       const motion::DatasetIndex& index, std::optional<float> gain = {}, size_t contents = 2);

}  // namespace emovae::eval
