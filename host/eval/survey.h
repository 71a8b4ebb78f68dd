#pragma once
// The paper's perception study, made runnable: a static page that shows people generated clips
// (and real takes as controls) one at a time in a seeded random order, asks which emotion each
// conveys and whether it is still its content, and gives the answers as CSV; then the answers
// of any number of participants tabulated, with confidence intervals, beside what the
// recognizers say of the same clips.
#include <filesystem>
#include <string>
#include <vector>

#include "host/eval/real_clips.h"

namespace emovae::eval {

struct SurveyClip {
  std::string id;       // c001, ...: all a participant sees of it
  std::string kind;     // "generated" or "real" (a control)
  std::string content;  // what the participant is asked whether it still is
  uint32_t target = 0;  // the style it should convey: an index of the survey's styles
  std::filesystem::path file, source;  // its copy in the survey folder; where it came from
};

struct SurveyOptions {
  std::filesystem::path from;  // generated clips with the index.csv of emovae generate --out-dir
  std::filesystem::path out;   // the survey folder: index.html, manifest.csv, clips/
  uint32_t clips = 20;         // generated clips shown (at most what `from` holds)
  uint32_t controls = 5;       // real styled takes shown among them (needs `real`, of these styles)
  uint64_t seed = 1;
  data::StyleNames styles = data::paper_styles();  // the answers offered: the labels of index.csv's emotion column
  std::string title = "Which emotion does this motion convey?";
};

// Chooses the clips (seeded), copies them into out/clips, writes out/manifest.csv, out/styles.txt
// and the page out/index.html; returns the trials in the order shown.
std::vector<SurveyClip> build_survey(const SurveyOptions& options, const RealClips* real);

// The survey's labels (styles.txt; a survey written before it holds the paper's).
data::StyleNames read_survey_styles(const std::filesystem::path& survey);
std::vector<SurveyClip> read_manifest(const std::filesystem::path& survey, const data::StyleNames& styles);

struct SurveyAnswer {
  std::string participant, clip, emotion, still;  // still: "yes" or "no"
  std::string where;  // "file:line", for errors found later (a clip the survey does not hold)
};
// Answer files as the page writes them; errors name the file, the line and the field.
std::vector<SurveyAnswer> read_answers(const std::vector<std::filesystem::path>& files, const data::StyleNames& styles);

// A share k/n with its 95% Wilson score interval.
struct Interval {
  size_t k = 0, n = 0;
  double share = 0, low = 0, high = 0;
};
Interval wilson(size_t k, size_t n);

// The answers per kind (generated, real) and target emotion: how often people named the
// target emotion and said it was still the content, with intervals; and beside them, on the
// same clips, what each recognizer says (when `recognizers` is given). Markdown.
std::string tabulate_survey(const std::vector<SurveyClip>& clips, const std::vector<SurveyAnswer>& answers,
                            const data::StyleNames& styles, const Recognizers* recognizers,
                            const std::vector<std::string>& contents);

}  // namespace emovae::eval
