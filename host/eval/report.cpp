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

std::vector<render::ReportPicture> draw_change_sheets(model::Model& model, const std::string& skeleton,
                                                      const motion::DatasetIndex& index, const std::filesystem::path& dir,
                                                      const std::string& format, const run::GenerationChoice& choice) {
  std::vector<render::ReportPicture> pictures;
  const data::StyleNames& labels = model.config().styles;
  // The content: kick (Bandai-Namco-1's, which has no emotional takes), else the first without
  // takes in every style, else the first of all; the styles: happy and sad, else the first two.
  const auto taught = contents_with_styled_takes(index, labels);
  auto is_untaught = [&](const std::string& c) { return !std::count(taught.begin(), taught.end(), c); };
  // In the order of cfg/content_label.txt (walk first on Bandai-Namco-2), not of the file names.
  auto neutral = index.select({labels.at(0)});
  auto rank = [&](const motion::MotionEntry& e) {
    return std::find(index.contents.begin(), index.contents.end(), e.content) - index.contents.begin();
  };
  std::stable_sort(neutral.begin(), neutral.end(), [&](const auto& a, const auto& b) { return rank(a) < rank(b); });
  auto first = [&](auto wanted) -> std::optional<motion::MotionEntry> {
    for (const auto& entry : neutral)
      if (wanted(entry.content)) return entry;
    return std::nullopt;
  };
  auto content = first([](const std::string& c) { return c == "kick"; });
  if (!content) content = first(is_untaught);
  if (!content) content = first([](const std::string&) { return true; });
  if (!content) return pictures;
  std::vector<std::string> shown_styles;
  if (data::style_position(labels, "happy") > 0 && data::style_position(labels, "sad") > 0) shown_styles = {"happy", "sad"};
  else
    for (const auto& s : data::styled(labels))
      if (shown_styles.size() < 2) shown_styles.push_back(s);
  const bool untaught = is_untaught(content->content);
  // Both styles in one device pass; the content read once more, to draw it under them.
  std::vector<run::GenerationJob> jobs;
  std::vector<motion::MotionEntry> styles;
  for (const std::string& name : shown_styles)
    if (const auto style = style_for(index, name)) {
      jobs.push_back({content->bvh, style->bvh, data::style_index(labels, name), 0.3f,
                      dir / (content->content + "_" + name + ".bvh")});
      styles.push_back(*style);
    }
  if (jobs.empty()) return pictures;
  const auto generated = run::generate(model, jobs, run::evaluation_settings(skeleton, choice));
  const motion::Motion original = motion::read_bvh(content->bvh);
  for (size_t j = 0; j < jobs.size(); ++j) {
    const auto sheet = fs::path(jobs[j].out).replace_extension(format);
    render::render_change_sheet({content->name() + " (content)", &original},
                                {content->content + " + the style of " + styles[j].name() + " (generated)", &generated[j]},
                                {8, 0.5, 0.0, 150}, sheet);
    pictures.push_back({content->content + (untaught ? ", which has no " + data::takes_words(labels) + "," : "") +
                            " with the style of " + styles[j].name() +
                            ": the generated skeleton over the content's, and how much each body part changed",
                        sheet});
  }
  return pictures;
}

void write_report_html(const std::filesystem::path& out, const std::string& title, const std::string& markdown,
                       const std::vector<render::ReportPicture>& pictures, model::Model& model, const std::string& skeleton,
                       const motion::DatasetIndex& index, const run::GenerationChoice& choice, size_t contents) {
  // Contents without styled takes first, the paper's table workload's before others (kick,
  // punch, ...: its use case); where every content has them all (Bandai-Namco-2), any content.
  const data::StyleNames& styles = model.config().styles;
  const auto taught = contents_with_styled_takes(index, styles);
  std::vector<motion::MotionEntry> shown;
  for (int pass = 0; pass < 3 && (pass < 2 || shown.empty()); ++pass)
    for (const auto& entry : index.select({styles.at(0)})) {
      const bool untaught = std::find(taught.begin(), taught.end(), entry.content) == taught.end();
      const bool in_table = data::paper_table3().row(entry.content) != nullptr;
      const bool new_content = std::none_of(shown.begin(), shown.end(), [&](const auto& e) { return e.content == entry.content; });
      const bool wanted = pass == 0 ? untaught && in_table : pass == 1 ? untaught : true;
      if (wanted && new_content && shown.size() < contents) shown.push_back(entry);
    }
  // Every pair in one device pass; each content read once more, to draw it under its clips.
  std::vector<run::GenerationJob> jobs;
  std::vector<std::string> groups, labels;
  for (const std::string& emotion : data::styled(styles)) {
    const auto style = style_for(index, emotion);
    if (!style) continue;
    for (const auto& content : shown) {
      jobs.push_back({content.bvh, style->bvh, data::style_index(styles, emotion), 0.3f, {}});
      groups.push_back(emotion + ", in the style of " + style->name());
      labels.push_back(content.content + " + " + emotion);
    }
  }
  std::map<std::filesystem::path, motion::Motion> originals;
  for (const auto& content : shown) originals.emplace(content.bvh, motion::read_bvh(content.bvh));
  std::vector<motion::Motion> generated;
  if (!jobs.empty()) generated = run::generate(model, jobs, run::evaluation_settings(skeleton, choice));
  std::vector<render::ReportClip> shown_clips;
  for (size_t j = 0; j < jobs.size(); ++j) shown_clips.push_back({groups[j], labels[j], &originals.at(jobs[j].content), &generated[j]});
  render::write_report_page(out, title, markdown, pictures, shown_clips);
}

}  // namespace emovae::eval
