#include "host/eval/report.h"

#include <algorithm>

#include "host/data/labels.h"
#include "host/eval/evaluation.h"
#include "host/render/contact_sheet.h"
#include "host/run/generation.h"

namespace emovae::eval {

std::vector<render::ReportPicture> draw_kick_sheets(model::Model& model, const std::string& skeleton,
                                                    const motion::DatasetIndex& index, const std::filesystem::path& dir,
                                                    const std::string& format, std::optional<float> gain) {
  std::vector<render::ReportPicture> pictures;
  auto kick = index.select({"normal"}, {"kick"});
  if (kick.empty()) return pictures;
  const motion::Motion content = motion::read_bvh(kick[0].bvh);
  for (const std::string emotion : {"happy", "sad"}) {
    auto styles = index.select({emotion}, {"walk"});
    if (styles.empty()) styles = index.select({emotion});
    if (styles.empty()) continue;
    run::GenerationJob job{kick[0].bvh, styles[0].bvh, model::emotion_index(emotion), 0.3f, dir / ("kick_" + emotion + ".bvh")};
    auto generated = run::generate(model, {job}, {false, 1, skeleton, gain});
    const auto sheet = dir / ("kick_" + emotion + "." + format);
    render::render_change_sheet({kick[0].name() + " (content)", &content},
                                {"kick + the style of " + styles[0].name() + " (generated)", &generated[0]}, {8, 0.5, 0.0, 150},
                                sheet);
    pictures.push_back({"kick, which has no emotional takes, with the style of " + styles[0].name() +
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
  std::vector<run::GenerationJob> jobs;
  std::vector<std::string> groups, labels;
  for (const std::string& emotion : motion::paper_emotions()) {
    auto styles = index.select({emotion}, {"walk"});
    if (styles.empty()) styles = index.select({emotion});
    if (styles.empty()) continue;
    for (const auto& content : shown) {
      jobs.push_back({content.bvh, styles[0].bvh, model::emotion_index(emotion), 0.3f, {}});
      groups.push_back(emotion + ", in the style of " + styles[0].name());
      labels.push_back(content.content + " + " + emotion);
    }
  }
  std::vector<motion::Motion> generated, originals;
  if (!jobs.empty()) generated = run::generate(model, jobs, {false, 1, skeleton, gain});
  for (const auto& job : jobs) originals.push_back(motion::read_bvh(job.content));
  std::vector<render::ReportClip> clips;
  for (size_t j = 0; j < jobs.size(); ++j) clips.push_back({groups[j], labels[j], &originals[j], &generated[j]});
  render::write_report_page(out, title, markdown, pictures, clips);
}

}  // namespace emovae::eval
