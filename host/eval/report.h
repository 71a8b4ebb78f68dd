#pragma once
// report.html of emovae study and emovae sweep: the report's tables and pictures, and a player
// of what a model does where it matters most, the contents without any styled take (kick,
// punch, respond, slash in Bandai-Namco-1; any content where every one has them all), each
// generated in every style of the model.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "host/model/vae.h"
#include "host/motion/dataset.h"
#include "host/render/report_page.h"
#include "host/run/generation.h"

namespace emovae::eval {

// The change sheets: a content generated with the style of a happy and of a sad walk
// (kick_happy / kick_sad on Bandai-Namco-1: kick has no emotional takes); on a data set without
// kick, the first content without takes in every style (else the first content) with the first
// walk of the model's first two styles. CONTENT_STYLE.bvh and its change sheet
// (render_change_sheet) in `dir`; the pictures, captioned, for report.html.
std::vector<render::ReportPicture> draw_change_sheets(model::Model& model, const std::string& skeleton,
                                                      const motion::DatasetIndex& index, const std::filesystem::path& dir,
                                                      const std::string& format, const run::GenerationChoice& choice = {});

// `model` generates up to `contents` contents with no emotional take (those of the paper's table
// workload first), each with the style of the
// first walk (else the first clip) of each emotion; written with the tables of `markdown` and
// the `pictures` into `out`, generated as `choice` says.
void write_report_html(const std::filesystem::path& out, const std::string& title, const std::string& markdown,
                       const std::vector<render::ReportPicture>& pictures, model::Model& model, const std::string& skeleton,
                       const motion::DatasetIndex& index, const run::GenerationChoice& choice = {},
                       size_t contents = 2);

}  // namespace emovae::eval
