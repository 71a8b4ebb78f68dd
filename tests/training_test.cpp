// Training: the Vulkan and Eigen backends step for step, resume bit for bit, checkpoints that
// refuse what does not fit, NaN stops, the epoch schedule, and learning on the real data set.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "host/run/checkpoint.h"
#include "host/run/safetensors.h"
#include "host/run/trainer.h"
#include "support/backends.h"

namespace emovae {
namespace {
namespace fs = std::filesystem;
using model::ModelConfig;

// Frames whose angles come from three latent factors (angle = A z + small noise, z ~ N(0, 1)),
// as (cos, sin) pairs like the data set's features: a VAE finds structure to encode, so its KL
// terms are of order one (on structureless frames they collapse to ~1e-6, where only rounding
// noise is left to compare).
std::vector<float> random_frames(uint32_t count, uint32_t features, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> loading(-1.0f, 1.0f);
  std::vector<float> a(features / 2 * 3);
  std::mt19937 fixed(99);  // one factor model for every set
  for (auto& v : a) v = loading(fixed);
  std::vector<float> frames;
  for (uint32_t f = 0; f < count; ++f) {
    float z[3] = {normal(rng), normal(rng), normal(rng)};
    for (uint32_t k = 0; k < features / 2; ++k) {
      float angle = a[3 * k] * z[0] + a[3 * k + 1] * z[1] + a[3 * k + 2] * z[2] + 0.05f * normal(rng);
      frames.push_back(std::cos(angle));
      frames.push_back(std::sin(angle));
    }
  }
  return frames;
}

// Frames of each style cut into clips of at most 40 frames (contents "c0", "c1", ...).
void add_clips(run::TrainingData& data, const std::string& style, uint32_t count, uint32_t seed) {
  const auto frames = random_frames(count, data.feature_count, seed);
  for (uint32_t first = 0, k = 0; first < count; first += 40, ++k) {
    const uint32_t n = std::min(40u, count - first);
    data.add_clip(std::vector<float>(frames.begin() + size_t(first) * data.feature_count,
                                     frames.begin() + size_t(first + n) * data.feature_count),
                  n, "c" + std::to_string(k), style);
  }
}

run::TrainingData synthetic_data(uint32_t per_emotion, uint32_t features = 132) {
  run::TrainingData data;
  data.feature_count = features;
  add_clips(data, "normal", per_emotion + 13, 1);
  for (uint32_t e = 1; e < 5; ++e) add_clips(data, model::emotion_names()[e], per_emotion + 7 * e, 10 + e);
  return data;
}

fs::path temp_path(const std::string& name) { return fs::temp_directory_path() / ("emovae_" + name + "_" + std::to_string(::getpid())); }

TEST(TrainingTest, EpochsVisitEveryStyleFrameOnceInSingleEmotionBatches) {
  auto data = synthetic_data(101);  // 108, 115, 122, 129 frames: none a multiple of 32
  const ModelConfig config;
  auto batches = run::epoch_batches(data, config, 32, 7, 0);
  std::vector<int> seen(data.frame_count(), 0);
  size_t partial = 0;
  for (const auto& b : batches) {
    ASSERT_GE(b.emotion, 1u);
    ASSERT_EQ(b.content_rows.size(), b.style_rows.size());
    for (uint32_t r : b.style_rows) {
      ASSERT_EQ(data.clips[data.clip_of[r]].style, model::emotion_names()[b.emotion]);
      seen[r]++;
    }
    for (uint32_t r : b.content_rows) ASSERT_EQ(data.clips[data.clip_of[r]].style, "normal");
    // The paper's objective: the mixed latents reconstruct the content frame, weight 1.
    ASSERT_EQ(b.mixed_targets, b.content_rows);
    ASSERT_EQ(b.mixed_weights, std::vector<float>(b.style_rows.size(), 1.0f));
    partial += b.style_rows.size() < 32;
  }
  for (uint32_t e = 1; e < 5; ++e)
    for (uint32_t r : data.emotions[e]) ASSERT_EQ(seen[r], 1);
  for (uint32_t r : data.content) ASSERT_EQ(seen[r], 0);
  EXPECT_EQ(partial, 4u);  // each emotion's last batch, kept
  auto again = run::epoch_batches(data, config, 32, 7, 0);
  EXPECT_EQ(again[3].style_rows, batches[3].style_rows);
  EXPECT_EQ(again[3].content_rows, batches[3].content_rows);
  EXPECT_NE(run::epoch_batches(data, config, 32, 7, 1)[0].style_rows, batches[0].style_rows);
}

struct RunResult {
  std::vector<run::StepRecord> steps;
  std::map<std::string, std::vector<float>> parameters;
};

RunResult train(nn::Backend& backend, const run::TrainingData& data, const ModelConfig& config, run::TrainOptions options,
                uint32_t max_steps = 0) {
  model::Model model(backend, config);
  options.max_steps = max_steps;
  run::Trainer trainer(model, data, options);
  trainer.record_steps(true);
  trainer.run();
  return {trainer.steps(), model.parameters().read(model::ParameterSet::Slot::Value)};
}

// 50 steps from one seed on lavapipe and on Eigen. The loss terms agree to 1e-4 relative per
// step (the bar). Parameters: both backends compute the same gradients up to float
// rounding (~1e-6 relative), which changes Adam's normalised update (about lr per step) by a
// similar fraction; only where a gradient is ~0 is m/sqrt(v) ill-conditioned, and there one
// step may move a parameter by up to ~lr on one backend and not the other. So no parameter may
// differ by more than lr (a single step's full move, out of 50), and the mean difference must
// stay below 1e-4 lr. A wrong gradient on either side moves parameters apart by ~lr every step.
TEST(TrainingTest, VulkanAndEigenTrainTheSameFor50Steps) {
  auto data = synthetic_data(700);
  run::TrainOptions options;
  options.batch = 64;
  options.epochs = 2;
  options.seed = 3;
  options.out = temp_path("equivalence.safetensors");
  ModelConfig config;
  auto gpu = train(testing::vulkan(), data, config, options, 50);
  auto cpu = train(testing::cpu(), data, config, options, 50);
  ASSERT_EQ(gpu.steps.size(), 50u);
  ASSERT_EQ(cpu.steps.size(), 50u);
  for (size_t s = 0; s < 50; ++s)
    for (size_t k = 0; k < cpu.steps[s].terms.size(); ++k) {
      float a = gpu.steps[s].terms[k], b = cpu.steps[s].terms[k];
      EXPECT_LE(std::abs(a - b), 1e-4f * std::abs(b)) << "step " << s << " term " << model::loss_names(config)[k];
    }
  double max_diff = 0, sum_diff = 0;
  size_t count = 0;
  for (const auto& [name, values] : cpu.parameters)
    for (size_t i = 0; i < values.size(); ++i) {
      double d = std::abs(double(values[i]) - gpu.parameters[name][i]);
      max_diff = std::max(max_diff, d);
      sum_diff += d;
      ++count;
    }
  const double lr = config.learning_rate;
  std::printf("parameters after 50 steps: max |vulkan - cpu| = %.3g, mean %.3g (bounds %.3g, %.3g)\n", max_diff,
              sum_diff / count, lr, 1e-4 * lr);
  EXPECT_LT(max_diff, lr);
  EXPECT_LT(sum_diff / count, 1e-4 * lr);
  EXPECT_LT(cpu.steps[49].terms[0], cpu.steps[0].terms[0]);  // and it learns
  fs::remove(options.out);
  testing::expect_no_validation_messages();
}

TEST(TrainingTest, AnInterruptedRunResumesBitForBit) {
  auto data = synthetic_data(150);
  for (nn::Backend* backend : {static_cast<nn::Backend*>(&testing::cpu()), static_cast<nn::Backend*>(&testing::vulkan())}) {
    run::TrainOptions options;
    options.batch = 48;
    options.epochs = 3;
    options.seed = 11;
    options.out = temp_path("straight.safetensors");
    options.log = temp_path("straight.csv");
    auto straight = train(*backend, data, ModelConfig{}, options);
    // Stopped mid-epoch (after 17 steps; an epoch here has 16 batches), then resumed.
    run::TrainOptions first = options;
    first.out = temp_path("interrupted.safetensors");
    first.log = temp_path("interrupted.csv");
    auto part = train(*backend, data, ModelConfig{}, first, 17);
    ASSERT_EQ(part.steps.size(), 17u);
    run::TrainOptions second = first;
    second.resume = first.out;
    auto rest = train(*backend, data, ModelConfig{}, second);
    ASSERT_EQ(part.steps.size() + rest.steps.size(), straight.steps.size());
    for (size_t s = 0; s < rest.steps.size(); ++s)
      ASSERT_EQ(rest.steps[s].terms, straight.steps[s + 17].terms) << backend->describe() << " step " << s + 17;
    EXPECT_EQ(rest.parameters, straight.parameters) << backend->describe();
    // The resumed run's log holds every epoch, as the straight run's does.
    std::ifstream a(*options.log), b(*first.log);
    std::string la, lb;
    size_t lines = 0;
    while (std::getline(a, la) && std::getline(b, lb)) {
      EXPECT_EQ(la.substr(0, la.find(",", la.find(",", la.find(",") + 1) + 1)), lb.substr(0, lb.find(",", lb.find(",", lb.find(",") + 1) + 1)));
      ++lines;
    }
    EXPECT_EQ(lines, 4u);
    for (const auto& p : {options.out, *options.log, first.out, *first.log}) fs::remove(p);
  }
}

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = temp_path("checkpoint.safetensors");
    model_ = std::make_unique<model::Model>(testing::cpu(), ModelConfig{});
    model_->parameters().initialize(5);
    run::save_checkpoint(path_, *model_, {});
  }
  void TearDown() override { fs::remove(path_); }
  std::string load_error(model::Model& into) {
    try {
      run::load_checkpoint(path_, into);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }
  fs::path path_;
  std::unique_ptr<model::Model> model_;
};

TEST_F(CheckpointTest, SavesAndLoadsEveryTensor) {
  model::Model other(testing::cpu(), ModelConfig{});
  run::load_checkpoint(path_, other);
  EXPECT_EQ(other.parameters().read(model::ParameterSet::Slot::Value),
            model_->parameters().read(model::ParameterSet::Slot::Value));
  auto file = run::read_safetensors(path_);
  EXPECT_EQ(file.tensors.at("encoders.fc0.weight").shape, (std::vector<int64_t>{2, 216, 137}));
  EXPECT_EQ(file.tensors.at("decoder.fc3.bias").shape, (std::vector<int64_t>{132}));
  EXPECT_EQ(file.metadata.at("kind"), "style-vae");
}

TEST_F(CheckpointTest, OtherLayerSizesAreRefusedNamingTheField) {
  ModelConfig smaller;
  smaller.hidden = {64, 128, 64};
  model::Model other(testing::cpu(), smaller);
  std::string error = load_error(other);
  EXPECT_NE(error.find("hidden layer sizes ([64,128,64] vs [216,648,216])"), std::string::npos) << error;
  model::Model evaluator(testing::cpu(), ModelConfig::evaluator());
  error = load_error(evaluator);
  EXPECT_NE(error.find("kind (evaluator vs style-vae)"), std::string::npos) << error;
}

TEST_F(CheckpointTest, TruncatedAndCorruptedFilesAreRefusedNamingTheTensorOrOffset) {
  auto size = fs::file_size(path_);
  fs::resize_file(path_, size - 1000);
  std::string error = load_error(*model_);
  EXPECT_NE(error.find("tensor '"), std::string::npos) << error;
  EXPECT_NE(error.find("file ends at byte " + std::to_string(size - 1000)), std::string::npos) << error;
  fs::resize_file(path_, 4);
  error = load_error(*model_);
  EXPECT_NE(error.find("too short"), std::string::npos) << error;
  {
    std::fstream f(path_, std::ios::in | std::ios::out | std::ios::binary);
    uint64_t huge = 1ull << 40;
    f.write(reinterpret_cast<const char*>(&huge), 8);
  }
  error = load_error(*model_);
  EXPECT_NE(error.find("header length at byte 0"), std::string::npos) << error;
  // A shape edited in the header.
  run::save_checkpoint(path_, *model_, {});
  std::string bytes;
  {
    std::ifstream in(path_, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto at = bytes.find("[2,216,137]", bytes.find("\"encoders.fc0.weight\""));
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 11, "[2,137,216]");
  std::ofstream(path_, std::ios::binary) << bytes;
  error = load_error(*model_);
  EXPECT_NE(error.find("tensor 'encoders.fc0.weight' has shape [2,137,216], expected [2,216,137]"), std::string::npos)
      << error;
}

TEST_F(CheckpointTest, AFailedSaveOverwritesNothing) {
  auto before = fs::file_size(path_);
  EXPECT_THROW(run::save_checkpoint(path_ / "not-a-folder" / "x.safetensors", *model_, {}), std::runtime_error);
  fs::create_directory(temp_path("is-a-folder"));
  EXPECT_THROW(run::save_checkpoint(temp_path("is-a-folder"), *model_, {}), std::runtime_error);
  fs::remove_all(temp_path("is-a-folder"));
  EXPECT_EQ(fs::file_size(path_), before);
  for (const auto& item : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(item.path().filename().string().find("is-a-folder.tmp"), std::string::npos);
}

TEST(TrainingTest, NanStopsTrainingNamingTheStepAndTermAndKeepsTheCheckpoint) {
  auto data = synthetic_data(100);
  run::TrainOptions options;
  options.batch = 32;
  options.epochs = 3;
  options.checkpoint_every = 1;
  options.out = temp_path("nan.safetensors");
  {
    model::Model model(testing::cpu(), ModelConfig{});
    run::Trainer(model, data, options).run();  // a good checkpoint after 3 epochs
  }
  auto good = fs::file_size(options.out);
  auto good_state = run::read_safetensors(options.out).metadata.at("training");
  data.frames[size_t(data.emotions[2][0]) * data.feature_count + 5] = std::nanf("");
  options.epochs = 6;
  options.resume = options.out;
  model::Model model(testing::cpu(), ModelConfig{});
  try {
    run::Trainer(model, data, options).run();
    FAIL() << "no error";
  } catch (const run::TrainingError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("step "), std::string::npos) << what;
    EXPECT_NE(what.find("loss term 'recon_style' is nan"), std::string::npos) << what;
  }
  EXPECT_EQ(fs::file_size(options.out), good);
  EXPECT_EQ(run::read_safetensors(options.out).metadata.at("training"), good_state);
  fs::remove(options.out);
}

// The bar on the real data set at the paper's settings: 20 epochs, batch 256.
TEST(RealDatasetTraining, TwentyEpochsReachThePapersReconstruction) {
  const char* env = std::getenv("EMOVAE_DATA");
  if (!env || !fs::is_directory(fs::path(env) / "data")) GTEST_SKIP() << "EMOVAE_DATA not set: skipped";
  auto data = run::load_training_data(motion::scan_dataset(env));
  run::TrainOptions options;
  options.epochs = 20;
  options.batch = 256;
  options.out = temp_path("real.safetensors");
  model::Model model(testing::cpu(), ModelConfig{});
  run::Trainer trainer(model, data, options);
  auto epochs = trainer.run();
  ASSERT_EQ(epochs.size(), 20u);
  for (const auto& e : epochs)
    std::printf("epoch %2u: recon content %.4f style %.4f mixed %.4f\n", e.epoch, e.terms[0], e.terms[1], e.terms[2]);
  EXPECT_GT(epochs[0].terms[0], 0.2f);
  EXPECT_LT(epochs.back().terms[0], 0.05f);
  EXPECT_LT(epochs.back().terms[1], 0.03f);
  fs::remove(options.out);
}

}  // namespace
}  // namespace emovae
