// The clip classifiers on clips whose classes differ in how they move, and the whole
// evaluation on the real data set with briefly trained models.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "host/eval/classifier.h"
#include "host/eval/evaluation.h"
#include "host/run/trainer.h"
#include "support/backends.h"

namespace emovae::eval {
namespace {
namespace fs = std::filesystem;

// Class k oscillates feature 0 at frequency k + 1; the pose (feature means) is the same for all,
// so only a classifier that looks at motion over time can tell them apart.
std::vector<float> oscillating_clip(int k, uint32_t frames, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0, 0.05f);
  std::vector<float> f;
  for (uint32_t t = 0; t < frames; ++t)
    for (int d = 0; d < 4; ++d) f.push_back((d == 0 ? std::sin(0.2f * float(k + 1) * float(t)) : 0.0f) + noise(rng));
  return f;
}

TEST(ClassifierTest, WindowsSeeMotionAndHeldOutGroupsAreNeverTrainedOn) {
  std::vector<Eigen::MatrixXd> clips;
  std::vector<int> labels, groups;
  for (int g = 0; g < 5; ++g)
    for (int k = 0; k < 3; ++k) {
      clips.push_back(window_descriptors(oscillating_clip(k, 120, uint32_t(10 * g + k)), 120, 4));
      labels.push_back(k);
      groups.push_back(g);
    }
  EXPECT_EQ(clips[0].rows(), (120 - 16) / 8 + 1);
  EXPECT_EQ(clips[0].cols(), 12);
  auto cv = cross_validate(clips, labels, groups, 3);
  EXPECT_EQ(cv.folds, 5u);
  EXPECT_EQ(cv.clips, 15u);
  EXPECT_GE(cv.clip_accuracy, 0.9);
  // Labels that carry no signal: held-out accuracy falls to about chance.
  std::vector<int> shuffled = {0, 1, 2, 2, 0, 1, 1, 2, 0, 0, 2, 1, 2, 1, 0};
  std::vector<Eigen::MatrixXd> same;
  for (int i = 0; i < 15; ++i) same.push_back(window_descriptors(oscillating_clip(0, 120, uint32_t(100 + i)), 120, 4));
  EXPECT_LE(cross_validate(same, shuffled, groups, 3).clip_accuracy, 0.6);
}

TEST(RealDatasetEvaluation, TheWholeTableFromBrieflyTrainedModels) {
  const char* env = std::getenv("EMOVAE_DATA");
  if (!env || !fs::is_directory(fs::path(env) / "data")) GTEST_SKIP() << "EMOVAE_DATA not set: skipped";
  auto index = motion::scan_dataset(env);
  auto data = run::load_training_data(index);
  const fs::path dir = fs::temp_directory_path() / ("emovae_eval_" + std::to_string(::getpid()));
  auto train = [&](model::ModelConfig config, uint32_t epochs, const std::string& name) {
    auto m = std::make_unique<model::Model>(testing::cpu(), config);
    run::TrainOptions o;
    o.epochs = epochs;
    o.out = dir / name;
    fs::create_directories(dir);
    run::Trainer(*m, data, o).run();
    return m;
  };
  auto model = train(model::ModelConfig{}, 2, "model.safetensors");
  auto evaluator = train(model::ModelConfig::evaluator(), 1, "evaluator.safetensors");
  EXPECT_THROW(evaluate(*model, data.skeleton, *model, index, {}), std::runtime_error);  // not an evaluator
  auto report = evaluate(*model, data.skeleton, *evaluator, index, {0.3f, dir, false});
  ASSERT_EQ(report.contents.size(), 14u);
  for (const auto& row : report.fid)
    for (double v : row) EXPECT_TRUE(std::isfinite(v) && v >= 0);
  EXPECT_EQ(report.clips[0] + report.clips[1] + report.clips[2] + report.clips[3], 14u * 44u);
  EXPECT_EQ(report.emotion_classifier.clips, 64u);
  EXPECT_EQ(report.content_classifier.clips, 174u);
  EXPECT_GT(report.emotion_classifier.clip_accuracy, 0.5);  // chance is 0.2
  for (const char* file : {"fid.csv", "fid.md", "fid.png", "recognition.csv", "recognition.md", "report.md"})
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace emovae::eval
