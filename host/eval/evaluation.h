#pragma once
// The paper's Table 3 and what goes beyond it: for every content label's normal clip and every
// style motion of the four emotions, the generated clip's FID to the content clip in the
// evaluator's latent space, averaged per emotion; and how often emotion and content
// classifiers, trained on real clips, recognise the target emotion and the content in the
// generated clips.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "host/eval/classifier.h"
#include "host/model/vae.h"
#include "host/motion/dataset.h"

namespace emovae::eval {

// The paper's Table 3 averages (angry, happy, sad, tired), printed beside ours.
constexpr std::array<double, 4> kPaperFidAverages = {0.162, 0.270, 0.172, 0.156};

struct EvaluationReport {
  std::vector<std::string> contents;        // table rows (the 14 content labels)
  std::vector<std::array<double, 4>> fid;   // [content][emotion]: mean over that emotion's style motions
  std::array<double, 4> fid_average{};      // mean of the rows
  CrossValidation emotion_classifier;       // held out by content: normal/angry/happy/sad/tired
  CrossValidation content_classifier;       // held out by style: the content labels
  std::array<double, 4> emotion_recognised{};  // share of generated clips classified as their target emotion
  std::array<double, 4> classified_normal{};   // share classified as normal
  std::array<double, 4> content_recognised{};  // share still classified as their content label
  std::array<size_t, 4> clips{};               // generated clips per emotion
};

struct EvaluationOptions {
  float alpha = 0.3f;
  std::filesystem::path out_dir;  // fid.csv, fid.md, fid.png, recognition.csv, recognition.md, report.md
  bool write_clips = false;       // also the 616 generated BVH files, under out_dir/clips
};

EvaluationReport evaluate(model::Model& generator, const std::string& skeleton, model::Model& evaluator,
                          const motion::DatasetIndex& index, const EvaluationOptions& options);

}  // namespace emovae::eval
