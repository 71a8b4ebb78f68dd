#pragma once
// The paper's Table 3 and what goes beyond it. For every content label's normal clip and every
// style motion of the four emotions (run::table_workload): the generated clip's FID to the
// content clip in the evaluator's latent space, averaged per emotion (the paper's table); and
// for each clip whether each recognizer (recognizers.h) finds the target emotion, the content,
// and both, and how close it stays to its content clip (scores.h). Beside the model, two
// references scored the same way: real emotional takes against their content's normal take
// (what a perfect transfer scores) and the model's own reconstruction at alpha 0 decoded as
// normal (what doing nothing scores).
#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "host/eval/real_clips.h"
#include "host/eval/scores.h"
#include "host/model/vae.h"
#include "host/run/generation.h"

namespace emovae::eval {

struct FidTable {
  std::vector<std::string> contents;        // rows: the table workload's contents (the paper's 14 on Bandai-Namco-1)
  std::vector<std::vector<double>> cells;   // [content][target - 1]: mean over that style's motions
  std::vector<double> average;              // mean of the rows
};

struct EvaluationReport {
  data::StyleNames styles;  // the model's: the targets are styles[1..]
  FidTable fid;
  Figures generated;       // the model on the table workload
  // The same for the workload's contents that have no emotional take at all (kick, punch,
  // respond, slash in Bandai-Namco-1): what a user's new motion meets, the paper's use case.
  Figures untaught;
  std::vector<std::string> untaught_contents;
  Figures reconstruction;  // alpha 0, decoded as normal
  // Planted-foot skate per content, in fid.contents' order (cm/s; NaN where nothing is planted):
  // the mean of its generated clips, and its content clip's own.
  std::vector<double> skate, content_skate;
};

// The evaluator VAE's seed in study and sweep alike, so that both score with the same evaluator.
constexpr uint64_t kEvaluatorSeed = 1;

struct EvaluationOptions {
  float alpha = 0.3f;
  run::GenerationChoice generation;  // a residual model's gain (unset: the model's), whether the feet are kept
  std::filesystem::path clip_dir;  // where to write the generated BVH files (none when empty)
};

// Scores clips against their content clips: target emotion, content label, closeness (aligned
// in time when `align`), FID in the evaluator's latent space.
std::vector<ClipScore> score_clips(const std::vector<const motion::Motion*>& clips,
                                   const std::vector<const motion::Motion*>& contents,
                                   const std::vector<uint32_t>& targets, const std::vector<int>& content_labels,
                                   const Recognizers& recognizers, model::Model& evaluator, bool align = false);

// Generates the jobs' clips as `choice` says (a residual model's change times its gain, the feet
// kept) and scores them.
std::vector<ClipScore> generate_and_score(model::Model& generator, const std::string& skeleton, model::Model& evaluator,
                                          const RealClips& real, const std::vector<run::GenerationJob>& jobs,
                                          const Recognizers& recognizers, const run::GenerationChoice& choice = {});

// The model on the table workload, recognised by recognizers trained on every real clip.
EvaluationReport evaluate(model::Model& generator, const std::string& skeleton, model::Model& evaluator,
                          const RealClips& real, const Recognizers& recognizers, const EvaluationOptions& options);

// Real takes in the styles of real.styles() of `contents` (every content with takes in all of
// them when empty) against the first neutral take of their content, recognised by recognizers that saw neither the take's content
// (emotion) nor its style (content); closeness after alignment in time.
std::vector<ClipScore> real_take_scores(const RealClips& real, model::Model& evaluator,
                                        const std::vector<std::string>& contents = {});

// The contents that have takes in every one of `styles` (the neutral one and the others).
std::vector<std::string> contents_with_styled_takes(const motion::DatasetIndex& index, const data::StyleNames& styles);

// Writes the study's tables into `dir`: fid.csv/.md and the heat map fid.<format> (means over
// seeds, the paper's Table 3 beside them: data/table3.csv), skate.csv/.md (planted-foot skate per content),
// results.csv/.md (the model, the references; mean and range over seeds),
// recognition.csv/.md (per target emotion), report.md (all of it). Returns report.md's text.
std::string write_reports(const std::filesystem::path& dir, const std::vector<EvaluationReport>& seeds,
                          const Figures& real_takes, const RealClips::Accuracy& accuracy, const std::string& format);

// emovae evaluate: each checkpoint (one per seed) generates and scores the table workload, the
// references are scored once, and the reports are written into `dir` (clips of the first model
// into `clip_dir` unless it is empty). Returns report.md's text. `progress` gets a line per
// stage (default: stderr).
std::string evaluate_checkpoints(nn::Backend& backend, const motion::DatasetIndex& index,
                                 const std::vector<std::filesystem::path>& models, const std::filesystem::path& evaluator,
                                 float alpha, const run::GenerationChoice& generation, const std::filesystem::path& dir,
                                 const std::filesystem::path& clip_dir, const std::string& format,
                                 const std::function<void(const std::string&)>& progress = {});

}  // namespace emovae::eval
