// Training: the Vulkan and Eigen backends step for step, resume bit for bit, checkpoints that
// refuse what does not fit, NaN stops, the epoch schedule, and learning on the real data set.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <filesystem>
#include <fstream>
#include <random>

#include "host/model/critic.h"
#include "host/model/generator.h"
#include "host/model/style_code.h"
#include "host/model/temporal.h"
#include "host/run/checkpoint.h"
#include "host/run/safetensors.h"
#include "host/run/trainer.h"
#include "host/run/weak_pairs.h"
#include "support/backends.h"

namespace emovae {
namespace {
namespace fs = std::filesystem;
using model::ModelConfig;

// Frames whose angles come from three latent factors (angle = A z + small noise, z ~ N(0, 1)),
// as (cos, sin) pairs like the data set's features: a VAE finds structure to encode, so its KL
// terms are of order one (on structureless frames they collapse to ~1e-6, where only rounding
// noise is left to compare).
// Clips whose frames come from three latent factors (angle = A z + small noise) that drift
// smoothly from frame to frame (an AR(1) process), as (cos, sin) pairs like the data set's
// features: a VAE finds structure to encode, in single frames and in windows of them, so its
// KL terms are of order one (on structureless frames they collapse to ~1e-6, where only
// rounding noise is left to compare).
std::vector<float> random_frames(uint32_t count, uint32_t features, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> loading(-1.0f, 1.0f);
  std::vector<float> a(features / 2 * 3);
  std::mt19937 fixed(99);  // one factor model for every set
  for (auto& v : a) v = loading(fixed);
  std::vector<float> frames;
  float z[3] = {normal(rng), normal(rng), normal(rng)};
  for (uint32_t f = 0; f < count; ++f) {
    for (float& v : z) v = 0.9f * v + 0.44f * normal(rng);  // stays N(0, 1)
    for (uint32_t k = 0; k < features / 2; ++k) {
      float angle = a[3 * k] * z[0] + a[3 * k + 1] * z[1] + a[3 * k + 2] * z[2] + 0.05f * normal(rng);
      frames.push_back(std::cos(angle));
      frames.push_back(std::sin(angle));
    }
  }
  return frames;
}

// Frames of each style cut into clips of at most `take` frames (contents "c0", "c1", ...).
void add_clips(run::TrainingData& data, const std::string& style, uint32_t count, uint32_t seed, uint32_t take = 40) {
  const auto frames = random_frames(count, data.feature_count, seed);
  for (uint32_t first = 0, k = 0; first < count; first += take, ++k) {
    const uint32_t n = std::min(take, count - first);
    data.add_clip(std::vector<float>(frames.begin() + size_t(first) * data.feature_count,
                                     frames.begin() + size_t(first + n) * data.feature_count),
                  n, "c" + std::to_string(k), style);
  }
}

// Takes of 40 frames; the style-code model's windows are 64 frames: it trains on takes of 100.
run::TrainingData synthetic_data(uint32_t per_emotion, uint32_t features = 132, uint32_t take = 40) {
  run::TrainingData data;
  data.feature_count = features;
  add_clips(data, "normal", per_emotion + 13, 1, take);
  for (uint32_t e = 1; e < 5; ++e) add_clips(data, data::paper_styles()[e], per_emotion + 7 * e, 10 + e, take);
  run::align_weak_pairs(data);  // clips of one content name pair up across styles
  return data;
}

// The objectives and model kinds beyond the paper's, each of which must train the same on both
// backends and resume bit for bit.
std::vector<std::pair<std::string, ModelConfig>> model_variants() {
  ModelConfig paper, weak, window, residual;
  weak.objective = model::Objective::WeakPairs;
  weak.mixed_weight = 0.1f;
  window.window = 5;
  window.mixed_weight = 0.3f;
  residual = weak;
  residual.residual = true;
  residual.window = 3;
  ModelConfig self;
  self.objective = model::Objective::Self;
  // Today's default (weak pairs at lambda 0, residual, one frame) with the window critic: a
  // weight large enough that its term moves the parameters as much as the reconstructions do.
  ModelConfig critic = weak;
  critic.mixed_weight = 0.0f;
  critic.residual = true;
  critic.critic_weight = 0.5f;
  ModelConfig change_critic = critic;
  change_critic.critic_input = model::CriticInput::Change;
  ModelConfig adversary = critic;  // the critic trained beside the model
  adversary.critic_training = model::CriticTraining::Adversarial;
  ModelConfig velocities = adversary;  // reading frames beside their velocities
  velocities.critic_input = model::CriticInput::Velocities;
  ModelConfig pairs = adversary;  // reading each generated frame beside the normal one it changes
  pairs.critic_input = model::CriticInput::Pairs;
  // The temporal model (model/temporal.h), alone and with an adversarial critic of velocities.
  const ModelConfig temporal = ModelConfig::temporal();
  ModelConfig temporal_adversary = temporal;
  temporal_adversary.critic_weight = 0.5f;
  temporal_adversary.critic_training = model::CriticTraining::Adversarial;
  temporal_adversary.critic_input = model::CriticInput::Velocities;
  // The style-code model (model/style_code.h) with its adversary, fewer channels than its default.
  ModelConfig style_code = ModelConfig::style_code();
  style_code.hidden = {32};
  style_code.latent = 32;
  return {{"paper", paper},
          {"weak pairs", weak},
          {"window 5", window},
          {"residual, window 3", residual},
          {"self", self},
          {"residual + critic", critic},
          {"residual + critic of changes", change_critic},
          {"residual + adversarial critic", adversary},
          {"residual + adversarial critic of velocities", velocities},
          {"residual + adversarial critic of pairs", pairs},
          {"temporal", temporal},
          {"temporal + adversarial critic of velocities", temporal_adversary},
          {"style-code", style_code}};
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
      ASSERT_EQ(data.clips[data.clip_of[r]].style, data::paper_styles()[b.emotion]);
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

// With a critic, each batch's first whole windows of content frames are runs of consecutive frames
// of one clip (its windows, once generated); the rest are drawn one by one as before.
TEST(TrainingTest, CriticBatchesStartWithWindowsOfConsecutiveContentFrames) {
  auto data = synthetic_data(101);
  data.add_clip(random_frames(20, data.feature_count, 5), 20, "short", "normal");  // shorter than a window
  ModelConfig config = model_variants()[5].second;
  size_t windows = 0, short_windows = 0;
  for (uint32_t epoch = 0; epoch < 3; ++epoch)
    for (const auto& b : run::epoch_batches(data, config, 70, 7, epoch)) {
      ASSERT_EQ(b.content_rows.size(), b.style_rows.size());
      for (size_t k = 0; k < b.style_rows.size() / model::kCriticWindow; ++k, ++windows) {
        const uint32_t start = b.content_rows[k * model::kCriticWindow];
        const run::Clip& clip = data.clips[data.clip_of[start]];
        ASSERT_EQ(clip.style, "normal");
        short_windows += clip.count < model::kCriticWindow;
        for (uint32_t i = 0; i < model::kCriticWindow; ++i)  // consecutive, the last frame repeated in a short clip
          ASSERT_EQ(b.content_rows[k * model::kCriticWindow + i], std::min(start + i, clip.first + clip.count - 1))
              << "window " << k << " frame " << i;
        if (clip.count >= model::kCriticWindow) ASSERT_LE(start + model::kCriticWindow, clip.first + clip.count);
        else ASSERT_EQ(start, clip.first);
      }
      for (uint32_t r : b.content_rows) ASSERT_EQ(data.clips[data.clip_of[r]].style, "normal");
    }
  EXPECT_GT(windows, 20u);
  EXPECT_GT(short_windows, 0u);
  // Without a critic nothing changes: the batches are those of the same objective.
  ModelConfig plain = config;
  plain.critic_weight = 0;
  const auto with = run::epoch_batches(data, config, 20, 7, 0), without = run::epoch_batches(data, plain, 20, 7, 0);
  ASSERT_EQ(with.size(), without.size());
  for (size_t i = 0; i < with.size(); ++i) ASSERT_EQ(with[i].content_rows, without[i].content_rows);  // under a window
}

// Styles that differ: each turns every angle by its own offset (0.3 radians a style). 15 clips
// of 80 frames per style, contents c0..c14, aligned into weak pairs.
run::TrainingData styled_data() {
  run::TrainingData data;
  data.feature_count = 132;
  for (uint32_t e = 0; e < 5; ++e) {
    auto frames = random_frames(1200, data.feature_count, 20 + e);
    for (size_t k = 0; k + 1 < frames.size(); k += 2) {
      const float angle = std::atan2(frames[k + 1], frames[k]) + 0.3f * float(e);
      frames[k] = std::cos(angle);
      frames[k + 1] = std::sin(angle);
    }
    for (uint32_t first = 0; first < 1200; first += 80)
      data.add_clip(std::vector<float>(frames.begin() + first * 132, frames.begin() + (first + 80) * 132), 80,
                    "c" + std::to_string(first / 80), data::paper_styles()[e]);
  }
  run::align_weak_pairs(data);
  return data;
}

// The critic learns to tell styles apart where they differ, the same way from the same seed,
// from windows of real takes, from the weak pairs' changes, from frames and velocities, or
// from pairs of normal and aligned frames.
TEST(TrainingTest, TheCriticLearnsTheStylesOfItsWindowsDeterministically) {
  const run::TrainingData data = styled_data();
  for (const size_t variant : {5, 6, 8, 9}) {
    const ModelConfig config = model_variants()[variant].second;
    const std::string what = model_variants()[variant].first;
    auto critic_of = [&](uint64_t seed, run::CriticReport& report) {
      model::Model model(testing::cpu(), config);
      nn::Allocations memory(testing::cpu());
      const nn::Tensor table = memory.alloc(data.frame_count(), data.feature_count);
      testing::cpu().write(table, data.frames);
      report = run::train_critic(model, data, table, seed);
      return model.critic_parameters()->read(model::ParameterSet::Slot::Value);
    };
    run::CriticReport report, again, other;
    const auto parameters = critic_of(4, report);
    // Frames: 5 styles x 15 clips x starts 0, 8, ..., 48 of 80 frames. Changes: the 15 normal
    // clips' windows, each unchanged and changed by its aligned take in each of the 4 styles.
    EXPECT_EQ(report.windows, 5u * 15u * 7u) << what;
    EXPECT_LT(report.epoch_losses.back(), 0.5f * report.epoch_losses.front()) << what;
    EXPECT_GT(report.accuracy, 0.9) << what;  // chance: 0.2
    EXPECT_EQ(critic_of(4, again), parameters) << what;
    EXPECT_EQ(again.epoch_losses, report.epoch_losses) << what;
    EXPECT_NE(critic_of(5, other), parameters) << what;
  }
}

struct RunResult {
  std::vector<run::StepRecord> steps;
  std::map<std::string, std::vector<float>> parameters;
};

// A critic trained once, on Eigen: each backend's critic training parts from the other's by
// rounding over its hundreds of steps, so runs that compare backends share one critic.
std::map<std::string, std::vector<float>> shared_critic(const run::TrainingData& data, const ModelConfig& config) {
  nn::CpuBackend& reference = testing::cpu_eigen();  // the Eigen reference: the same critic whatever BLAS is installed
  model::Model model(reference, config);
  nn::Allocations memory(reference);
  const nn::Tensor table = memory.alloc(data.frame_count(), data.feature_count);
  reference.write(table, data.frames);
  run::train_critic(model, data, table, 3);
  return model.critic_parameters()->read(model::ParameterSet::Slot::Value);
}

// `critic`: the critic parameters to train against (instead of training the model's own).
RunResult train(nn::Backend& backend, const run::TrainingData& data, const ModelConfig& config, run::TrainOptions options,
                uint32_t max_steps = 0, const std::map<std::string, std::vector<float>>* critic = nullptr) {
  model::Model model(backend, config);
  if (critic) {
    model.critic_parameters()->write(model::ParameterSet::Slot::Value, *critic);
    options.train_critic = false;
  }
  options.max_steps = max_steps;
  run::Trainer trainer(model, data, options);
  trainer.record_steps(true);
  trainer.run();
  auto parameters = model.parameters().read(model::ParameterSet::Slot::Value);
  if (config.has_adversary())  // trained beside the model: part of what must come out the same
    parameters.merge(model.critic_parameters()->read(model::ParameterSet::Slot::Value));
  return {trainer.steps(), parameters};
}

// f() with Eigen's products blocked for an L1 cache of `kib` KiB: their sums over k cut into
// other blocks (of 32 terms for 8 KiB, 72 for 16 KiB, against a few hundred for today's L1
// caches), added in another order. Eigen's blocking is process-wide; it is put back after.
template <class F>
auto with_l1_cache(std::ptrdiff_t kib, F f) {
  struct Restore {
    std::ptrdiff_t l1 = Eigen::l1CacheSize(), l2 = Eigen::l2CacheSize(), l3 = Eigen::l3CacheSize();
    ~Restore() { Eigen::setCpuCacheSizes(l1, l2, l3); }
  } restore;
  Eigen::setCpuCacheSizes(kib * 1024, restore.l2, restore.l3);
  return f();
}

struct ParameterDifference {
  double max = 0, mean = 0;
};

ParameterDifference difference(const RunResult& a, const RunResult& b) {
  ParameterDifference d;
  size_t count = 0;
  for (const auto& [name, values] : a.parameters)
    for (size_t i = 0; i < values.size(); ++i) {
      const double diff = std::abs(double(values[i]) - b.parameters.at(name)[i]);
      d.max = std::max(d.max, diff);
      d.mean += diff;
      ++count;
    }
  d.mean /= double(count);
  return d;
}

// The runs that watch a critic's error over epochs: 12 epochs of batches of 128 (4 windows).
run::TrainOptions critic_run_options(const std::string& name) {
  run::TrainOptions options;
  options.batch = 128;
  options.epochs = 12;
  options.seed = 2;
  options.out = temp_path(name + ".safetensors");
  return options;
}

// The critic's term reaches the decoder: trained with a real weight, the generated windows come
// to look more like the batch's style to the critic than with a negligible one (the same
// critic, the same batches: only the weight differs).
TEST(TrainingTest, TheCriticsTermTeachesTheDecoderTheStyle) {
  const run::TrainingData data = styled_data();
  ModelConfig weighted = model_variants()[5].second, negligible = weighted;
  weighted.critic_weight = 1.0f;
  negligible.critic_weight = 1e-6f;
  const run::TrainOptions options = critic_run_options("critic");
  auto last_epoch_critic = [&](const ModelConfig& config) {
    const auto steps = train(testing::cpu(), data, config, options).steps;
    const size_t critic = model::loss_names(config).size() - 1, per_epoch = steps.size() / options.epochs;
    double sum = 0;
    for (size_t s = steps.size() - per_epoch; s < steps.size(); ++s) sum += steps[s].terms[critic];
    return sum / double(per_epoch);
  };
  const double with = last_epoch_critic(weighted), without = last_epoch_critic(negligible);
  std::printf("critic's error in the last epoch: weight 1 %.4f, weight 1e-6 %.4f\n", with, without);
  EXPECT_LT(with, 0.5 * without);
  fs::remove(options.out);
}

// The adversarial critic learns beside the model: with a negligible weight the model ignores
// it and the critic alone learns to tell the generated windows (its extra class) from the real
// takes' styles, so its error falls over the epochs well below the first step's, which is the
// pretrained critic's (it has never seen a generated window; frozen, it would stay there).
TEST(TrainingTest, TheAdversarialCriticLearnsToTellGeneratedWindowsFromReal) {
  const run::TrainingData data = styled_data();
  ModelConfig config = model_variants()[7].second;
  config.critic_weight = 1e-6f;
  const run::TrainOptions options = critic_run_options("adversary");
  model::Model model(testing::cpu(), config);
  run::Trainer trainer(model, data, options);
  ASSERT_TRUE(trainer.critic().has_value());  // trained on the real takes first
  const auto pretrained = model.critic_parameters()->read(model::ParameterSet::Slot::Value);
  trainer.record_steps(true);
  trainer.run();
  const auto& steps = trainer.steps();
  const size_t adversary = model::loss_names(config).size() - 1, per_epoch = steps.size() / options.epochs;
  ASSERT_EQ(model::loss_names(config)[adversary], "adversary");
  auto epoch_mean = [&](size_t epoch) {
    double sum = 0;
    for (size_t s = epoch * per_epoch; s < (epoch + 1) * per_epoch; ++s) sum += steps[s].terms[adversary];
    return sum / double(per_epoch);
  };
  // The first step's error is the pretrained critic's, before it ever saw a generated window.
  const double first = steps[0].terms[adversary], last = epoch_mean(options.epochs - 1);
  std::printf("adversary's error: first step %.4f, first epoch %.4f, last epoch %.4f\n", first, epoch_mean(0), last);
  EXPECT_GT(first, 0);
  EXPECT_LT(last, 0.5 * first);
  EXPECT_NE(model.critic_parameters()->read(model::ParameterSet::Slot::Value), pretrained);
  fs::remove(options.out);
}

// The first step's parameter gradients (every term: reconstructions, KLs, critic) on lavapipe
// and on Eigen, from the same parameters and batch: sums of a few hundred products each, so
// float32 rounding leaves them within ~sqrt(terms) 2^-24 ~ 1e-6 of each other relative to their
// norm; 1e-5 leaves room. A wrong or missing gradient path differs by far more (its share of
// the norm). Unlike the parameters after many steps, this does not depend on whether rounding
// tips a ReLU unit or an Adam step the other way.
// The data each variant trains on in the tests below: a critic learns styles that differ, the
// style-code model reads windows of 64 frames.
const run::TrainingData& data_for(const ModelConfig& config, const run::TrainingData& plain, const run::TrainingData& styled,
                                  const run::TrainingData& long_takes) {
  return config.kind == model::ModelKind::StyleCode ? long_takes : config.has_critic() ? styled : plain;
}

TEST(TrainingTest, VulkanAndEigenComputeTheSameFirstGradients) {
  const auto plain = synthetic_data(700), styled = styled_data(), long_takes = synthetic_data(700, 132, 100);
  for (const auto& [variant, config] : model_variants()) {
    run::TrainOptions options;
    options.batch = 64;
    options.epochs = 1;
    options.seed = 3;
    options.max_steps = 1;
    options.out = temp_path("gradients.safetensors");
    const run::TrainingData& data = data_for(config, plain, styled, long_takes);
    std::map<std::string, std::vector<float>> critic;
    if (config.has_critic()) {
      critic = shared_critic(data, config);
      options.train_critic = false;
    }
    std::vector<float> gradients[2];
    int which = 0;
    for (nn::Backend* backend : {static_cast<nn::Backend*>(&testing::cpu()), static_cast<nn::Backend*>(&testing::vulkan())}) {
      model::Model model(*backend, config);
      if (config.has_critic()) model.critic_parameters()->write(model::ParameterSet::Slot::Value, critic);
      run::Trainer trainer(model, data, options);
      trainer.run();
      gradients[which] = backend->read(model.parameters().flat_gradients());
      if (config.has_adversary() || config.has_style_adversary()) {  // and the critic's own step's
        const auto critic_gradients = backend->read(model.critic_parameters()->flat_gradients());
        gradients[which].insert(gradients[which].end(), critic_gradients.begin(), critic_gradients.end());
      }
      ++which;
    }
    double norm = 0, difference = 0;
    for (size_t k = 0; k < gradients[0].size(); ++k) {
      norm += double(gradients[0][k]) * gradients[0][k];
      difference += (double(gradients[0][k]) - gradients[1][k]) * (double(gradients[0][k]) - gradients[1][k]);
    }
    EXPECT_GT(norm, 0) << variant;
    EXPECT_LT(std::sqrt(difference), 1e-5 * std::sqrt(norm)) << variant;
    fs::remove(options.out);
  }
  testing::expect_no_validation_messages();
}

// 50 steps from one seed on lavapipe and on Eigen, for every objective and model kind.
// Loss terms: both backends compute the same sums up to float rounding, 1e-4 relative, plus
// 1e-6 absolute for the KL terms, which cancel terms of order one (1 + log var - mu^2 - var):
// their rounding is ~4 L u ~ 1e-6 absolute however small the KL itself becomes. Once the
// parameters have parted by rounding (below), a term may differ by more: where Eigen with
// another rounding (below) differs from the reference by more than that bound at a step,
// Vulkan may differ by twice the largest difference (the KL terms of the critics' variants
// after 25 steps or so).
// Parameters: the same gradients up to rounding (~1e-6 relative) change Adam's normalised
// update (about lr per step) by a similar fraction; but where a gradient is ~0, or a ReLU unit
// sits at its kink for some frame, rounding decides the step, and the trajectories part by up
// to ~lr per such step, growing with the steps. How far rounding alone takes them apart is
// measured, not guessed: the same 50 steps on Eigen with 1 and with 3 threads against 2 (other
// row blocks: other rounding in the weight gradients, whose blocks are the output features;
// a row's own sums do not depend on its block), and on 2 threads with the sums over k cut
// into blocks of 32 and of 72 terms (same math, other rounding in every product). One
// rounding alone may happen to round as the reference does where another does not: the
// critic of pairs parts by 1e-8 on 1 thread, by 1e-4 on 3; the residual window-3 model by 6e-10
// on average with blocks of 32, by 7e-7 with blocks of 72, and Vulkan by 6e-8 (ReLU units at
// their kinks). The CPU backend with the system's BLAS (nn/blas.h) is one more rounding of the
// same math, held to the same bounds against Eigen. Vulkan may differ from Eigen by the larger
// of lr and twice the largest of these, at most and on average (1e-4 lr on average where
// rounding leaves no trace). A wrong gradient
// moves whole tensors apart by ~lr every step: a mean difference far above either bound.
// A critic trains on the clips' styles: on the factor-model clips, where every style is drawn
// from one distribution, it learns noise, so the critics' variants train on styles that differ.
TEST(TrainingTest, VulkanAndEigenTrainTheSameFor50Steps) {
  const auto plain = synthetic_data(700), styled = styled_data(), long_takes = synthetic_data(700, 132, 100);
  nn::CpuBackend one_thread(1, false), three_threads(3, false);  // Eigen's products, other blockings
  for (const auto& [variant, config] : model_variants()) {
    const run::TrainingData& data = data_for(config, plain, styled, long_takes);
    run::TrainOptions options;
    options.batch = 64;
    options.epochs = 2;
    options.seed = 3;
    options.out = temp_path("equivalence.safetensors");
    const auto critic = config.has_critic() ? shared_critic(data, config) : std::map<std::string, std::vector<float>>{};
    const auto* shared = config.has_critic() ? &critic : nullptr;
    auto gpu = train(testing::vulkan(), data, config, options, 50, shared);
    auto cpu = train(testing::cpu_eigen(), data, config, options, 50, shared);
    auto blas = train(testing::cpu(), data, config, options, 50, shared);
    const RunResult other_roundings[] = {train(one_thread, data, config, options, 50, shared),
                                         train(three_threads, data, config, options, 50, shared),
                                         with_l1_cache(8, [&] { return train(testing::cpu_eigen(), data, config, options, 50, shared); }),
                                         with_l1_cache(16, [&] { return train(testing::cpu_eigen(), data, config, options, 50, shared); })};
    ASSERT_EQ(gpu.steps.size(), 50u) << variant;
    ASSERT_EQ(cpu.steps.size(), 50u) << variant;
    const auto names = model::loss_names(config);
    size_t measured = 0;  // terms whose bound is rounding's measured difference
    for (size_t s = 0; s < 50; ++s)
      for (size_t k = 0; k < cpu.steps[s].terms.size(); ++k) {
        const float a = gpu.steps[s].terms[k], b = cpu.steps[s].terms[k];
        const float floor = names[k].rfind("kl", 0) == 0 ? 1e-6f : 0.0f;
        float rounding = 0;
        for (const RunResult& other : other_roundings) rounding = std::max(rounding, 2 * std::abs(other.steps[s].terms[k] - b));
        measured += rounding > 1e-4f * std::abs(b) + floor;
        EXPECT_LE(std::abs(a - b), std::max(1e-4f * std::abs(b) + floor, rounding))
            << variant << " step " << s << " term " << names[k];
      }
    if (measured) std::printf("%s: %zu of the terms held to twice rounding's difference\n", variant.c_str(), measured);
    const double lr = config.learning_rate;
    ParameterDifference rounding;
    for (const RunResult& other : other_roundings) {
      const ParameterDifference d = difference(cpu, other);
      rounding = {std::max(rounding.max, d.max), std::max(rounding.mean, d.mean)};
    }
    const ParameterDifference backends = difference(cpu, gpu);
    std::printf("%s: parameters after 50 steps: |vulkan - cpu| max %.3g, mean %.3g; rounding alone (Eigen on 1 or 3 "
                "threads, or its sums over k in other blocks) max %.3g, mean %.3g\n",
                variant.c_str(), backends.max, backends.mean, rounding.max, rounding.mean);
    EXPECT_LT(backends.max, std::max(lr, 2 * rounding.max)) << variant;
    EXPECT_LT(backends.mean, std::max(1e-4 * lr, 2 * rounding.mean)) << variant;
    const ParameterDifference products = difference(cpu, blas);
    std::printf("%s: |%s - cpu| max %.3g, mean %.3g\n", variant.c_str(), testing::cpu().describe().c_str(), products.max,
                products.mean);
    EXPECT_LT(products.max, std::max(lr, 2 * rounding.max)) << variant << ": " << testing::cpu().describe();
    EXPECT_LT(products.mean, std::max(1e-4 * lr, 2 * rounding.mean)) << variant << ": " << testing::cpu().describe();
    // And it learns: the last ten steps' loss below the first ten's (one step's loss depends on
    // its batch's style, which a critic's term makes plain).
    double first = 0, last = 0;
    for (size_t s = 0; s < 10; ++s) {
      first += model::total_loss(config, cpu.steps[s].terms);
      last += model::total_loss(config, cpu.steps[40 + s].terms);
    }
    EXPECT_LT(last, first) << variant;
    fs::remove(options.out);
  }
  testing::expect_no_validation_messages();
}

// A style-code model's settings that do not fit it are refused at once, naming what.
TEST(TrainingTest, StyleCodeConfigsThatDoNotFitAreRefusedNamingWhat) {
  auto refused = [](ModelConfig c, const std::string& text) {
    try {
      model::Model model(testing::cpu(), c);
      ADD_FAILURE() << "no error, expected one naming " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  ModelConfig c = ModelConfig::style_code();
  c.hidden = {64, 64};
  refused(c, "one hidden size");
  c = ModelConfig::style_code();
  c.residual = false;
  refused(c, "adds a change");
  c = ModelConfig::style_code();
  c.set_styles({"normal"});
  refused(c, "at least two styles");
  c = ModelConfig::style_code();
  c.critic_training = model::CriticTraining::Frozen;
  refused(c, "adversary trained beside it");
  c = ModelConfig::style_code();
  c.latent = 0;
  refused(c, "code (latent)");
  // A style-code model is given each feature's mean and spread over the data's frames (spreads
  // floored), and change scale 0 where a feature never moves; the other models none of them.
  run::TrainingData data = synthetic_data(100, 132, 100);
  for (size_t r = 0; r < data.frame_count(); ++r) data.frames[r * 132 + 5] = 0.25f;
  for (size_t r = 0; r < data.frame_count(); ++r) data.frames[r * 132 + 9] = 1.0f + 1e-4f * float(r % 3);  // spread 8e-5
  const ModelConfig given = run::conditioned_on(ModelConfig::style_code(), data);
  ASSERT_EQ(given.change_scales.size(), 132u);
  ASSERT_EQ(given.feature_spreads.size(), 132u);
  for (size_t f : {0, 5, 9, 77, 131}) {
    double mean = 0, square = 0;
    for (size_t r = 0; r < data.frame_count(); ++r) mean += data.frames[r * 132 + f] / double(data.frame_count());
    for (size_t r = 0; r < data.frame_count(); ++r) square += std::pow(data.frames[r * 132 + f] - mean, 2);
    const double spread = std::max(std::sqrt(square / double(data.frame_count())), double(ModelConfig::kFeatureSpreadFloor));
    EXPECT_NEAR(given.feature_means[f], mean, 1e-6) << "feature " << f;
    EXPECT_NEAR(given.feature_spreads[f], spread, 1e-6 * spread) << "feature " << f;
    EXPECT_EQ(given.change_scales[f], f == 5 ? 0.0f : 1.0f) << "feature " << f;
  }
  EXPECT_EQ(given.feature_spreads[9], ModelConfig::kFeatureSpreadFloor);
  EXPECT_TRUE(run::conditioned_on(ModelConfig{}, data).feature_spreads.empty());
  // Training data without a take of a window's length.
  c = ModelConfig::style_code();
  c.hidden = {16};
  c.latent = 8;
  model::Model model(testing::cpu(), c);
  run::TrainOptions options;
  options.out = temp_path("short.safetensors");
  try {
    run::Trainer trainer(model, synthetic_data(100), options);
    trainer.run();
    ADD_FAILURE() << "no error for takes shorter than a window";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("at least 64 frames"), std::string::npos) << e.what();
  }
  fs::remove(options.out);
}

// The style-code adversary's R1 weight: the penalty logged on a penalty step is gamma times
// the same squared gradient (step 0 is one: the same weights, the same real windows), and with
// gamma 0 there is none, so the critic steps without it (its hinge at step 1 differs).
TEST(TrainingTest, StyleCodePenaltyIsWeightedByGammaAndOffAtZero) {
  const auto data = synthetic_data(700, 132, 100);
  ModelConfig config = ModelConfig::style_code();
  config.hidden = {32};
  config.latent = 32;
  run::TrainOptions options;
  options.batch = 64;
  options.epochs = 1;
  options.seed = 5;
  options.out = temp_path("gamma.safetensors");
  const auto names = model::loss_names(config);
  const size_t penalty = std::find(names.begin(), names.end(), "penalty") - names.begin();
  const size_t critic = std::find(names.begin(), names.end(), "critic") - names.begin();
  ASSERT_LT(penalty, names.size());
  ASSERT_LT(critic, names.size());
  std::map<float, RunResult> runs;
  for (float gamma : {0.0f, 2.0f, 4.0f}) {
    config.penalty_gamma = gamma;
    runs[gamma] = train(testing::cpu_eigen(), data, config, options, 2);
    ASSERT_EQ(runs[gamma].steps.size(), 2u) << gamma;
  }
  const float two = runs[2.0f].steps[0].terms[penalty], four = runs[4.0f].steps[0].terms[penalty];
  EXPECT_GT(two, 0.0f);
  EXPECT_NEAR(four, 2.0f * two, 1e-5f * four);
  EXPECT_EQ(runs[2.0f].steps[1].terms[penalty], 0.0f);  // not a penalty step
  for (const auto& step : runs[0.0f].steps) EXPECT_EQ(step.terms[penalty], 0.0f);
  EXPECT_EQ(runs[0.0f].steps[0].terms[critic], runs[2.0f].steps[0].terms[critic]);  // before either update
  EXPECT_NE(runs[0.0f].steps[1].terms[critic], runs[2.0f].steps[1].terms[critic]);
  fs::remove(options.out);
}

// A style-code model with feature means and spreads trains on its data as a model without them
// on the standardised data: the same terms, step for step.
TEST(TrainingTest, StyleCodeTrainsInStandardisedUnits) {
  run::TrainingData data = synthetic_data(700, 132, 100);
  ModelConfig standard = run::conditioned_on(ModelConfig::style_code(), data);
  standard.hidden = {32};
  standard.latent = 32;
  ASSERT_EQ(standard.feature_spreads.size(), 132u);
  ModelConfig plain = standard;
  plain.feature_means.clear();
  plain.feature_spreads.clear();
  run::TrainingData standardised = data;
  standardised.frames = model::standardized_features(standard, data.frames);
  run::TrainOptions options;
  options.batch = 64;
  options.epochs = 1;
  options.seed = 5;
  options.out = temp_path("units.safetensors");
  const RunResult a = train(testing::cpu_eigen(), data, standard, options, 3);
  const RunResult b = train(testing::cpu_eigen(), standardised, plain, options, 3);
  const RunResult raw = train(testing::cpu_eigen(), data, plain, options, 3);
  ASSERT_EQ(a.steps.size(), 3u);
  ASSERT_EQ(b.steps.size(), 3u);
  for (size_t s = 0; s < 3; ++s) EXPECT_EQ(a.steps[s].terms, b.steps[s].terms) << "step " << s;
  EXPECT_NE(a.steps[0].terms, raw.steps[0].terms);  // the units matter
  fs::remove(options.out);
}

TEST(TrainingTest, AnInterruptedRunResumesBitForBit) {
  const auto frames = synthetic_data(150), long_takes = synthetic_data(150, 132, 100);
  const auto variants = model_variants();
  // The paper's, weak pairs + window + residual, the critic (trained again when resuming), the
  // adversarial critic (resumed from the checkpoint, with its Adam moments), the temporal model
  // alone and with an adversarial critic, and the style-code model.
  for (const auto* variant : {&variants[0], &variants[3], &variants[5], &variants[7], &variants[10], &variants[11], &variants[12]})
    for (nn::Backend* backend : {static_cast<nn::Backend*>(&testing::cpu()), static_cast<nn::Backend*>(&testing::vulkan())}) {
      const ModelConfig& config = variant->second;
      const run::TrainingData& data = config.kind == model::ModelKind::StyleCode ? long_takes : frames;
      const std::string who = variant->first + " on " + backend->describe();
      run::TrainOptions options;
      options.batch = 48;
      options.epochs = 3;
      options.seed = 11;
      options.out = temp_path("straight.safetensors");
      options.log = temp_path("straight.csv");
      auto straight = train(*backend, data, config, options);
      // Stopped mid-epoch (after 17 steps; an epoch here has 16 batches), then resumed.
      run::TrainOptions first = options;
      first.out = temp_path("interrupted.safetensors");
      first.log = temp_path("interrupted.csv");
      auto part = train(*backend, data, config, first, 17);
      ASSERT_EQ(part.steps.size(), 17u) << who;
      run::TrainOptions second = first;
      second.resume = first.out;
      auto rest = train(*backend, data, config, second);
      ASSERT_EQ(part.steps.size() + rest.steps.size(), straight.steps.size()) << who;
      for (size_t s = 0; s < rest.steps.size(); ++s)
        ASSERT_EQ(rest.steps[s].terms, straight.steps[s + 17].terms) << who << " step " << s + 17;
      EXPECT_EQ(rest.parameters, straight.parameters) << who;
      // The resumed run's log holds every epoch, as the straight run's does.
      std::ifstream a(*options.log), b(*first.log);
      std::string la, lb;
      size_t lines = 0;
      while (std::getline(a, la) && std::getline(b, lb)) {
        EXPECT_EQ(la.substr(0, la.find(",", la.find(",", la.find(",") + 1) + 1)), lb.substr(0, lb.find(",", lb.find(",", lb.find(",") + 1) + 1)));
        ++lines;
      }
      EXPECT_EQ(lines, 4u) << who;
      for (const auto& p : {options.out, *options.log, first.out, *first.log}) fs::remove(p);
    }
}

// Each checkpoint of a style VAE stores, for each of its styles, the style encoder's statistics
// averaged over that style's takes (what `generate --emotion` takes without a style clip),
// checked against a plain loop over the takes, each encoded on its own; a damaged value is
// refused by the style's name; the temporal model, which reads no style clip, stores none.
TEST(TrainingTest, CheckpointsStoreEachStylesStatistics) {
  const auto data = synthetic_data(150);
  run::TrainOptions options;
  options.batch = 48;
  options.epochs = 1;
  options.seed = 3;
  options.out = temp_path("statistics.safetensors");
  const ModelConfig config;
  {
    model::Model model(testing::cpu(), config);
    run::Trainer(model, data, options).run();
  }
  model::Model model(testing::cpu(), run::checkpoint_config(options.out));
  run::TrainingState state = run::load_checkpoint(options.out, model);
  const uint32_t latent = config.latent, labels = uint32_t(config.styles.size());
  ASSERT_EQ(state.style_statistics.size(), size_t(labels) * 2 * latent);
  model::Generator generator(model);
  for (uint32_t label = 0; label < labels; ++label) {
    std::vector<double> sum(2 * latent, 0.0);
    int takes = 0;
    for (const run::Clip& clip : data.clips) {
      if (clip.style != config.styles[label]) continue;
      const std::vector<float> frames(data.frames.begin() + size_t(clip.first) * data.feature_count,
                                      data.frames.begin() + size_t(clip.first + clip.count) * data.feature_count);
      const auto z = generator.encode({frames, {clip.count}}, 1, std::vector<uint32_t>(clip.count, label));
      for (uint32_t c = 0; c < latent; ++c) {
        double mean = 0, square = 0;
        for (uint32_t r = 0; r < clip.count; ++r) mean += z[r * latent + c];
        mean /= clip.count;
        for (uint32_t r = 0; r < clip.count; ++r) square += (z[r * latent + c] - mean) * (z[r * latent + c] - mean);
        sum[c] += mean;
        sum[latent + c] += square / clip.count;
      }
      ++takes;
    }
    ASSERT_GT(takes, 1) << config.styles[label];
    for (uint32_t i = 0; i < 2 * latent; ++i)
      EXPECT_NEAR(state.style_statistics[label * 2 * latent + i], sum[i] / takes, 1e-5 * (1 + std::abs(sum[i] / takes)))
          << config.styles[label] << " value " << i;
  }
  // One value of one style not finite: refused, naming the style.
  state.style_statistics[3 * 2 * latent + 1] = NAN;
  run::save_checkpoint(options.out, model, state);
  try {
    run::load_checkpoint(options.out, model);
    ADD_FAILURE() << "a damaged statistic was loaded";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("tensor 'style_statistics' holds a non-finite value for style 'sad'"), std::string::npos)
        << e.what();
  }
  // The temporal model stores none.
  {
    model::Model temporal(testing::cpu(), ModelConfig::temporal());
    run::Trainer(temporal, data, options).run();
  }
  model::Model temporal(testing::cpu(), run::checkpoint_config(options.out));
  EXPECT_TRUE(run::load_checkpoint(options.out, temporal).style_statistics.empty());
  fs::remove(options.out);
}

// The temporal model's epoch: clips of 32 consecutive frames of one take (a take shorter than
// that repeats its last frame), every half clip, covering every frame of every style's takes; each clip's own
// style; targets: the aligned take's frame for a normal clip whose content has one (weight 1),
// the clip itself where it is already in the batch's style (weight 1), else none (weight 0).
TEST(TrainingTest, TemporalEpochsCutEveryTakeIntoClipsWithTheirStylesAndTargets) {
  const auto data = synthetic_data(101);
  const ModelConfig config = ModelConfig::temporal();
  const auto batches = run::epoch_batches(data, config, 64, 7, 0);
  std::vector<int> covered(data.frame_count(), 0);
  size_t aligned = 0, none = 0, own = 0;
  for (const auto& b : batches) {
    ASSERT_GE(b.emotion, 1u);
    ASSERT_LT(b.emotion, 5u);
    ASSERT_EQ(b.style_rows.size(), b.clip_styles.size() * model::kTemporalClip);
    ASSERT_LE(b.clip_styles.size(), 2u);
    ASSERT_EQ(b.mixed_targets.size(), b.style_rows.size());
    for (size_t k = 0; k < b.clip_styles.size(); ++k) {
      const uint32_t first = b.style_rows[k * model::kTemporalClip];
      const run::Clip& clip = data.clips[data.clip_of[first]];
      EXPECT_EQ(data::paper_styles()[b.clip_styles[k]], clip.style);
      for (uint32_t f = 0; f < model::kTemporalClip; ++f) {
        const size_t i = k * model::kTemporalClip + f;
        const uint32_t row = b.style_rows[i];
        ASSERT_EQ(row, std::min(first + f, clip.first + clip.count - 1));  // consecutive, inside its take
        covered[row]++;
        const auto& takes = data.aligned[b.emotion][row];
        if (b.clip_styles[k] == 0 && !takes.empty()) {
          EXPECT_NE(std::find(takes.begin(), takes.end(), b.mixed_targets[i]), takes.end());
          EXPECT_EQ(b.mixed_weights[i], 1.0f);
          ++aligned;
        } else if (b.clip_styles[k] == b.emotion) {
          EXPECT_EQ(b.mixed_targets[i], row);
          EXPECT_EQ(b.mixed_weights[i], 1.0f);
          ++own;
        } else {
          EXPECT_EQ(b.mixed_weights[i], 0.0f);
          ++none;
        }
      }
    }
  }
  EXPECT_GT(aligned, 0u);
  EXPECT_GT(own, 0u);
  EXPECT_GT(none, 0u);
  for (uint32_t row = 0; row < data.frame_count(); ++row) EXPECT_GT(covered[row], 0) << "row " << row;
  const auto again = run::epoch_batches(data, config, 64, 7, 0);
  EXPECT_EQ(again[3].style_rows, batches[3].style_rows);
  EXPECT_NE(run::epoch_batches(data, config, 64, 7, 1)[0].style_rows, batches[0].style_rows);
}

// Weak pairs: where the batch's emotion has a take of the content frame's content, the mixed
// term's target is a frame of that take (weight 1), elsewhere the content frame (weight lambda).
TEST(TrainingTest, WeakPairsTargetAlignedFramesOfTheSameContent) {
  auto data = synthetic_data(101);
  data.aligned[3].assign(data.frame_count(), {});  // no sad takes aligned: sad batches keep their content targets
  ModelConfig config;
  config.objective = model::Objective::WeakPairs;
  config.mixed_weight = 0.25f;
  size_t aligned = 0, kept = 0;
  for (const auto& b : run::epoch_batches(data, config, 32, 5, 2))
    for (size_t r = 0; r < b.content_rows.size(); ++r) {
      const auto& takes = data.aligned[b.emotion][b.content_rows[r]];
      if (takes.empty()) {
        EXPECT_EQ(b.mixed_targets[r], b.content_rows[r]);
        EXPECT_EQ(b.mixed_weights[r], 0.25f);
        ++kept;
      } else {
        EXPECT_NE(std::find(takes.begin(), takes.end(), b.mixed_targets[r]), takes.end());
        const run::Clip& take = data.clips[data.clip_of[b.mixed_targets[r]]];
        EXPECT_EQ(take.style, data::paper_styles()[b.emotion]);
        EXPECT_EQ(take.content, data.clips[data.clip_of[b.content_rows[r]]].content);
        EXPECT_EQ(b.mixed_weights[r], 1.0f);
        ++aligned;
      }
    }
  EXPECT_GT(aligned, 100u);
  EXPECT_GT(kept, 50u);
}

// Weak pairs of styles other than the paper's (Bandai-Namco-2's) pair up the same way, and the
// alignments, computed in parallel, do not depend on the thread count.
TEST(TrainingTest, WeakPairsOfAnyStylesAreTheSameOnAnyThreadCount) {
  run::TrainingData data;
  data.styles = {"normal", "elderly", "youthful"};
  data.feature_count = 132;
  add_clips(data, "normal", 150, 1);
  add_clips(data, "elderly", 170, 2);
  add_clips(data, "youthful", 90, 3);
  data.add_clip(random_frames(30, 132, 4), 30, "c0", "active");  // not one of the styles: no pairs, no style set
  EXPECT_EQ(data.emotions.size(), 3u);
  EXPECT_EQ(data.emotions[1].size(), 170u);
  EXPECT_EQ(data.emotions[2].size(), 90u);
  run::align_weak_pairs(data, 1);
  const auto one = data.aligned;
  run::align_weak_pairs(data, 3);
  EXPECT_EQ(data.aligned, one);
  size_t targets = 0;
  for (uint32_t row : data.content) {
    targets += data.aligned[1][row].size() + data.aligned[2][row].size();
    for (uint32_t e = 1; e < 3; ++e)
      for (uint32_t t : data.aligned[e][row]) {
        EXPECT_EQ(data.clips[data.clip_of[t]].style, data.styles[e]);
        EXPECT_EQ(data.clips[data.clip_of[t]].content, data.clips[data.clip_of[row]].content);
      }
  }
  // Contents c0..c3 have normal and elderly takes, c0..c2 youthful ones: one target per pair.
  EXPECT_EQ(targets, 150u + (40u + 40u + 40u));
}

// The alignment: a take played at another speed is matched frame for frame to the moment it
// shows; a take over twice as long is matched to its best stretch.
TEST(TrainingTest, AlignmentFindsTheSameMomentInAStretchedTake) {
  auto signal = [](double t) { return std::vector<float>{float(std::sin(t)), float(std::cos(1.7 * t)), float(t / 10)}; };
  std::vector<float> a, b, c;
  const uint32_t n = 60;
  for (uint32_t i = 0; i < n; ++i) for (float v : signal(i * 0.1)) a.push_back(v);
  for (uint32_t j = 0; j < 90; ++j) for (float v : signal(j * 0.1 / 1.5)) b.push_back(v);   // 1.5x slower
  for (uint32_t j = 0; j < 200; ++j) for (float v : signal(j * 0.1 - 5.0)) c.push_back(v);  // a from frame 50 on
  auto ab = run::align_clips(a.data(), n, b.data(), 90, 3);
  for (uint32_t i = 0; i < n; ++i) EXPECT_NEAR(double(ab[i]), 1.5 * i, 2.0) << "frame " << i;
  EXPECT_EQ(ab.front(), 0u);
  EXPECT_EQ(ab.back(), 89u);
  auto ac = run::align_clips(a.data(), n, c.data(), 200, 3);
  for (uint32_t i = 0; i < n; ++i) EXPECT_NEAR(double(ac[i]), 50.0 + i, 1.0) << "frame " << i;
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

// The whole configuration travels with the weights: objective, window, residual decoder and the
// generation gain come back as saved; a gain on a model without a residual decoder is refused.
TEST_F(CheckpointTest, TheConfigurationComesBackAndAGainNeedsAResidualModel) {
  ModelConfig chosen;
  chosen.objective = model::Objective::WeakPairs;
  chosen.mixed_weight = 0.0f;
  chosen.window = 3;
  chosen.residual = true;
  chosen.gain = 1.25f;
  model::Model m(testing::cpu(), chosen);
  m.parameters().initialize(2);
  run::save_checkpoint(path_, m, {});
  EXPECT_EQ(run::checkpoint_config(path_).to_json(), chosen.to_json());
  nlohmann::json plain = chosen.to_json();
  plain["residual"] = false;
  try {
    ModelConfig::from_json(plain);
    ADD_FAILURE() << "a gain without a residual decoder was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("field 'gain' is 1.25"), std::string::npos) << e.what();
  }
  // The critic's weight comes back; a critic needs the residual decoder's single frames.
  ModelConfig with_critic = chosen;
  with_critic.window = 1;
  with_critic.critic_weight = 0.03f;
  with_critic.critic_input = model::CriticInput::Change;
  EXPECT_EQ(ModelConfig::from_json(with_critic.to_json()).to_json(), with_critic.to_json());
  EXPECT_EQ(ModelConfig::from_json(with_critic.to_json()).critic_weight, 0.03f);
  EXPECT_EQ(ModelConfig::from_json(with_critic.to_json()).critic_input, model::CriticInput::Change);
  // An adversarial critic comes back, reads frames only, and is part of what a checkpoint must match.
  ModelConfig adversary = with_critic;
  adversary.critic_input = model::CriticInput::Frames;
  adversary.critic_training = model::CriticTraining::Adversarial;
  EXPECT_EQ(ModelConfig::from_json(adversary.to_json()).critic_training, model::CriticTraining::Adversarial);
  EXPECT_NE(adversary.difference(with_critic).find("adversarial critic"), std::string::npos);
  nlohmann::json on_changes = adversary.to_json();
  on_changes["critic_input"] = "change";
  EXPECT_THROW(ModelConfig::from_json(on_changes), std::runtime_error);
  model::ModelOverrides asked;
  asked.critic_training = "adversarial";
  asked.critic_input = "change";
  try {
    asked.applied_to(with_critic);
    ADD_FAILURE() << "an adversarial critic of changes was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("an adversarial critic reads frames"), std::string::npos) << e.what();
  }
  asked.critic_training = "sometimes";
  EXPECT_THROW(asked.applied_to(with_critic), std::invalid_argument);
  nlohmann::json windowed = with_critic.to_json();
  windowed["window"] = 3;
  try {
    ModelConfig::from_json(windowed);
    ADD_FAILURE() << "a critic on a window of frames was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("field 'critic_weight': a critic needs the residual decoder"), std::string::npos)
        << e.what();
  }
  // The temporal model's config comes back, its weights with it; one whose views cannot be made
  // (channels not in vec4 texels), which would not add a change, or whose critic cannot read its
  // clips is refused naming why.
  ModelConfig temporal = ModelConfig::temporal();
  temporal.cycle_weight = 0.25f;
  temporal.smooth_weight = 3.0f;
  temporal.critic_weight = 0.1f;
  temporal.critic_input = model::CriticInput::Velocities;
  const ModelConfig back = ModelConfig::from_json(temporal.to_json());
  EXPECT_EQ(back.to_json(), temporal.to_json());
  EXPECT_EQ(back.kind, model::ModelKind::Temporal);
  EXPECT_EQ(back.cycle_weight, 0.25f);
  EXPECT_EQ(back.smooth_weight, 3.0f);
  EXPECT_NE(temporal.difference(ModelConfig{}).find("kind"), std::string::npos);
  // The style-code model's, with its adversary, comes back too.
  ModelConfig style_code = ModelConfig::style_code();
  style_code.penalty_gamma = 0.25f;
  const ModelConfig coded = ModelConfig::from_json(style_code.to_json());
  EXPECT_EQ(coded.to_json(), style_code.to_json());
  EXPECT_EQ(coded.kind, model::ModelKind::StyleCode);
  EXPECT_TRUE(coded.has_style_adversary());
  EXPECT_EQ(coded.penalty_gamma, 0.25f);
  // A checkpoint from before the field was trained with the pilot's written gamma.
  nlohmann::json older = style_code.to_json();
  older.erase("penalty_gamma");
  EXPECT_EQ(ModelConfig::from_json(older).penalty_gamma, 10.0f);
  nlohmann::json negative = style_code.to_json();
  negative["penalty_gamma"] = -1.0f;
  try {
    ModelConfig::from_json(negative);
    ADD_FAILURE() << "a negative R1 weight was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("field 'penalty_gamma' is -1"), std::string::npos) << e.what();
  }
  // Resuming refuses a checkpoint whose adversary or still features differ, naming which.
  ModelConfig without = style_code;
  without.critic_weight = 0.0f;
  EXPECT_NE(style_code.difference(without).find("style adversary (yes vs no)"), std::string::npos);
  ModelConfig scaled = style_code;
  scaled.change_scales.assign(scaled.features, 0.5f);
  EXPECT_NE(style_code.difference(scaled).find("change scales (0 vs 132 values"), std::string::npos);
  const ModelConfig scaled_back = ModelConfig::from_json(scaled.to_json());
  EXPECT_EQ(scaled_back.change_scales, scaled.change_scales);
  // The units it reads come back; other units are another model to resume; a spread below the
  // floor (a division by nearly 0) is refused naming the feature.
  ModelConfig in_units = style_code;
  in_units.feature_means.assign(in_units.features, 0.5f);
  in_units.feature_spreads.assign(in_units.features, 0.25f);
  const ModelConfig units_back = ModelConfig::from_json(in_units.to_json());
  EXPECT_EQ(units_back.feature_means, in_units.feature_means);
  EXPECT_EQ(units_back.feature_spreads, in_units.feature_spreads);
  EXPECT_NE(style_code.difference(in_units).find("feature means and spreads"), std::string::npos);
  nlohmann::json tiny = in_units.to_json();
  tiny["feature_spreads"][7] = 1e-6f;
  try {
    ModelConfig::from_json(tiny);
    ADD_FAILURE() << "a spread of 1e-6 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("at feature 7, expected a spread in [0.01"), std::string::npos) << e.what();
  }
  // A checkpoint from before the scales names its still features: scale 0 there, 1 elsewhere.
  nlohmann::json stills = style_code.to_json();
  stills.erase("change_scales");
  stills["still_features"] = {3, 4};
  const std::vector<float> from_stills = ModelConfig::from_json(stills).change_scales;
  ASSERT_EQ(from_stills.size(), 132u);
  EXPECT_EQ(from_stills[3], 0.0f);
  EXPECT_EQ(from_stills[4], 0.0f);
  EXPECT_EQ(from_stills[5], 1.0f);
  nlohmann::json short_scales = style_code.to_json();
  short_scales["change_scales"] = {1.0f, 2.0f};
  try {
    ModelConfig::from_json(short_scales);
    ADD_FAILURE() << "two change scales for 132 features were accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'change_scales' has 2 values, expected one per feature (132)"), std::string::npos)
        << e.what();
  }
  for (const auto& [field, value, message] :
       {std::tuple<std::string, nlohmann::json, std::string>{"hidden", nlohmann::json::array({250}), "multiples of 4"},
        {"residual", false, "adds a change"},
        {"critic_input", "pairs", "reads its generated clips"},
        {"kind", "spectral", "expected style-vae, temporal, style-code or evaluator"}}) {
    nlohmann::json bad = temporal.to_json();
    bad[field] = value;
    try {
      ModelConfig::from_json(bad);
      ADD_FAILURE() << field << " " << value.dump() << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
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

// Learning on the real data set at the paper's settings (20 epochs, batch 256): the content and
// style reconstructions fall below 0.05 and 0.03 (mean squared error of cos/sin features).
TEST(RealDatasetTraining, TwentyEpochsReachThePapersReconstruction) {
  const char* env = std::getenv("EMOVAE_DATA");
  if (!env || !fs::is_directory(fs::path(env) / "data")) GTEST_SKIP() << "EMOVAE_DATA not set: skipped";
  if (const char* memory = std::getenv("EMOVAE_VK_MEMORY"); memory && std::string(memory) == "discrete")
    GTEST_SKIP() << "Eigen only: it runs in the pass with mapped memory";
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
