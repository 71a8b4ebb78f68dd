#include "host/eval/report.h"

#include <algorithm>
#include <map>

#include "host/data/labels.h"
#include "host/eval/evaluation.h"
#include "host/render/contact_sheet.h"
#include "host/run/generation.h"

namespace emovae::eval {
namespace fs = std::filesystem;

namespace {

// The style clip shown for an emotion: its first walk, else its first take of any content.
std::optional<motion::MotionEntry> style_for(const motion::DatasetIndex& index, const std::string& emotion) {
  auto styles = index.select({emotion}, {"walk"});
  if (styles.empty()) styles = index.select({emotion});
  if (styles.empty()) return std::nullopt;
  return styles[0];
}

}  // namespace

std::vector<render::ReportPicture> draw_kick_sheets(model::Model& model, const std::string& skeleton,
                                                    const motion::DatasetIndex& index, const std::filesystem::path& dir,
                                                    const std::string& format, std::optional<float> gain) {
  std::vector<render::ReportPicture> pictures;
  auto kick = index.select({"normal"}, {"kick"});
  if (kick.empty()) return pictures;
  // Both emotions in one device pass; the kick read once more, to draw it under them.
  std::vector<run::GenerationJob> jobs;
  std::vector<motion::MotionEntry> styles;
  for (const std::string emotion : {"happy", "sad"})
    if (const auto style = style_for(index, emotion)) {
      jobs.push_back({kick[0].bvh, style->bvh, model::emotion_index(emotion), 0.3f, dir / ("kick_" + emotion + ".bvh")});
      styles.push_back(*style);
    }
  if (jobs.empty()) return pictures;
  const auto generated = run::generate(model, jobs, {false, 1, skeleton, gain});
  const motion::Motion content = motion::read_bvh(kick[0].bvh);
  for (size_t j = 0; j < jobs.size(); ++j) {
    const auto sheet = fs::path(jobs[j].out).replace_extension(format);
    render::render_change_sheet({kick[0].name() + " (content)", &content},
                                {"kick + the style of " + styles[j].name() + " (generated)", &generated[j]}, {8, 0.5, 0.0, 150},
                                sheet);
    pictures.push_back({"kick, which has no emotional takes, with the style of " + styles[j].name() +
                            ": the generated skeleton over the content's, and how much each body part changed",
                        sheet});
  }
  return pictures;
}

void write_report_html(const std::filesystem::path& out, const std::string& title, const std::string& markdown,
                       const std::vector<render::ReportPicture>& pictures, model::Model& model, const std::string& skeleton,
                       const motion::DatasetIndex& index, std::optional<float> gain, size_t contents) {
  // The paper's table workload's contents first (kick, punch, ...: its use case), then any.
  const auto taught = contents_with_emotional_takes(index);
  std::vector<motion::MotionEntry> shown;
  for (bool table_only : {true, false})
    for (const auto& entry : index.select({"normal"})) {
      const bool untaught = std::find(taught.begin(), taught.end(), entry.content) == taught.end();
      const bool in_table = data::paper_table3().row(entry.content) != nullptr;
      const bool new_content = std::none_of(shown.begin(), shown.end(), [&](const auto& e) { return e.content == entry.content; });
      if (untaught && (in_table || !table_only) && new_content && shown.size() < contents) shown.push_back(entry);
    }
  // Every pair in one device pass; each content read once more, to draw it under its clips.
  std::vector<run::GenerationJob> jobs;
  std::vector<std::string> groups, labels;
  for (const std::string& emotion : motion::paper_emotions()) {
    const auto style = style_for(index, emotion);
    if (!style) continue;
    for (const auto& content : shown) {
      jobs.push_back({content.bvh, style->bvh, model::emotion_index(emotion), 0.3f, {}});
      groups.push_back(emotion + ", in the style of " + style->name());
      labels.push_back(content.content + " + " + emotion);
    }
  }
  std::map<std::filesystem::path, motion::Motion> originals;
  for (const auto& content : shown) originals.emplace(content.bvh, motion::read_bvh(content.bvh));
  std::vector<motion::Motion> generated;
  if (!jobs.empty()) generated = run::generate(model, jobs, {false, 1, skeleton, gain});
  std::vector<render::ReportClip> shown_clips;
  for (size_t j = 0; j < jobs.size(); ++j) shown_clips.push_back({groups[j], labels[j], &originals.at(jobs[j].content), &generated[j]});
  render::write_report_page(out, title, markdown, pictures, shown_clips);
}

}  // namespace emovae::eval
