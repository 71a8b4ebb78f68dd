// Generation: AdaIN's alpha at its ends, both backends giving the same motion, BVH that reads
// back, and the refusals (other skeleton, wrong model kind, bad alpha or emotion).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "host/model/style_code.h"
#include "host/motion/features.h"
#include "host/run/batch_plan.h"
#include "host/run/checkpoint.h"
#include "host/run/emotion_track.h"
#include "host/run/generation.h"
#include "host/run/style_statistics.h"
#include "support/backends.h"

namespace emovae {
namespace {
namespace fs = std::filesystem;

// A clip on a 22-joint chain with 6 channels per joint (132 features, like the data set).
motion::Motion chain_clip(uint32_t frames, uint32_t seed, uint32_t joints = 22) {
  motion::Motion m;
  for (uint32_t j = 0; j < joints; ++j) {
    motion::Joint joint;
    joint.name = "j" + std::to_string(j);
    joint.parent = int(j) - 1;
    joint.offset = {0, j ? 5.0 : 0.0, 0};
    joint.channels = {motion::Channel::Xposition, motion::Channel::Yposition, motion::Channel::Zposition,
                      motion::Channel::Zrotation, motion::Channel::Xrotation, motion::Channel::Yrotation};
    joint.first_channel = j * 6;
    m.skeleton.joints.push_back(joint);
  }
  m.skeleton.joints.back().has_end_site = true;
  m.frame_count = frames;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-170, 170);
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t j = 0; j < joints; ++j) {
      m.values.insert(m.values.end(), {double(f), j ? 5.0 : 90.0, 0.0});
      for (int k = 0; k < 3; ++k) m.values.push_back(angle(rng));
    }
  return m;
}

class GenerationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("emovae_generation_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    motion::write_bvh(chain_clip(70, 1), dir_ / "content.bvh");
    motion::write_bvh(chain_clip(45, 2), dir_ / "style.bvh");
    motion::write_bvh(chain_clip(10, 3, 21), dir_ / "other_skeleton.bvh");
    // A briefly trained model (its weights only need to be the same on both backends).
    model::Model model(testing::cpu(), model::ModelConfig{});
    model.parameters().initialize(4);
    run::TrainingState state;
    state.skeleton = chain_clip(1, 0).skeleton.signature();
    run::save_checkpoint(dir_ / "model.safetensors", model, state);
    model::Model evaluator(testing::cpu(), model::ModelConfig::evaluator());
    evaluator.parameters().initialize(5);
    run::save_checkpoint(dir_ / "evaluator.safetensors", evaluator, {});
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  std::unique_ptr<model::Model> load(nn::Backend& backend, std::string& skeleton) {
    auto m = std::make_unique<model::Model>(backend, run::checkpoint_config(dir_ / "model.safetensors"));
    skeleton = run::load_checkpoint(dir_ / "model.safetensors", *m).skeleton;
    return m;
  }
  run::GenerationJob job(float alpha, uint32_t emotion, const std::string& out = "") {
    return {dir_ / "content.bvh", dir_ / "style.bvh", emotion, alpha, out.empty() ? fs::path() : dir_ / out};
  }
  static fs::path dir_;
};
fs::path GenerationTest::dir_;

std::vector<float> features_of(const motion::Motion& m) { return motion_features(m, motion::feature_layout(m.skeleton)); }

// Two backends' motions, clip for clip: features within 1e-4 (as for the paper's model), so
// angles within 1e-4 radians over the radius of their (cos, sin) pair.
void expect_same_motions(const std::vector<motion::Motion>& a, const std::vector<motion::Motion>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t j = 0; j < a.size(); ++j) {
    const auto layout = motion::feature_layout(a[j].skeleton);
    const auto features = motion_features(a[j], layout);
    for (size_t f = 0; f < a[j].frame_count; ++f)
      for (size_t k = 0; k < layout.rotation_columns.size(); ++k) {
        const size_t col = layout.rotation_columns[k];
        const double r = std::hypot(features[f * 132 + 2 * k], features[f * 132 + 2 * k + 1]);
        ASSERT_LE(std::abs(std::remainder(a[j].frame(f)[col] - b[j].frame(f)[col], 360.0)), 57.3 * 1e-4 / std::max(r, 1e-3))
            << "clip " << j << " frame " << f << " channel " << col;
      }
  }
}

TEST_F(GenerationTest, AlphaZeroIsTheContentsOwnReconstruction) {
  std::string skeleton;
  auto model = load(testing::cpu(), skeleton);
  auto generated = run::generate(*model, {job(0.0f, 0)}, {false, 1, skeleton});
  // The content clip through the content encoder (means) and the decoder, both as normal.
  model::Generator g(*model);
  motion::Motion content = motion::read_bvh(dir_ / "content.bvh");
  auto latents = g.encode({features_of(content), {70}}, 0, std::vector<uint32_t>(70, 0));
  auto mixed = g.mix(latents, g.encode({features_of(motion::read_bvh(dir_ / "style.bvh")), {45}}, 1, std::vector<uint32_t>(45, 0)),
                     {{0, 70, 0, 45, 0.0f}});
  EXPECT_EQ(mixed, latents);  // alpha 0: AdaIN leaves the content latents as they are
  auto reconstruction = g.decode(latents, model::one_hot(std::vector<uint32_t>(70, 0), 5));
  auto layout = motion::feature_layout(content.skeleton);
  motion::Motion expected = motion::motion_from_features(reconstruction, 70, content, layout);
  EXPECT_EQ(generated[0].values, expected.values);
}

TEST_F(GenerationTest, AlphaOneTakesTheStyleLatentMeanAndDeviation) {
  std::string skeleton;
  auto model = load(testing::cpu(), skeleton);
  model::Generator g(*model);
  auto zc = g.encode({features_of(motion::read_bvh(dir_ / "content.bvh")), {70}}, 0, std::vector<uint32_t>(70, 0));
  auto zs = g.encode({features_of(motion::read_bvh(dir_ / "style.bvh")), {45}}, 1, std::vector<uint32_t>(45, 3));
  auto mixed = g.mix(zc, zs, {{0, 70, 0, 45, 1.0f}});
  for (int c = 0; c < 3; ++c) {
    auto stats = [&](const std::vector<float>& z, size_t n) {
      double m = 0, v = 0;
      for (size_t r = 0; r < n; ++r) m += z[r * 3 + c] / double(n);
      for (size_t r = 0; r < n; ++r) v += (z[r * 3 + c] - m) * (z[r * 3 + c] - m) / double(n);
      return std::pair{m, std::sqrt(v)};
    };
    auto [ms, ss] = stats(zs, 45);
    auto [mc, sc] = stats(zc, 70);
    auto [mo, so] = stats(mixed, 70);
    EXPECT_NEAR(mo, ms, 1e-5 * (1 + std::abs(ms))) << "latent " << c;
    // AdaIN's sigma is sqrt(var + eps) on both sides, so std(out) = sigma_y * std(x) / sigma_x
    // (equal to the style's std when var >> eps); float rounding: 1e-4 relative.
    const double eps = model->config().adain_epsilon;
    EXPECT_NEAR(so, std::sqrt(ss * ss + eps) * sc / std::sqrt(sc * sc + eps), 1e-4 * ss) << "latent " << c;
  }
}

TEST_F(GenerationTest, VulkanAndEigenGenerateTheSameMotion) {
  std::string skeleton;
  auto cpu_model = load(testing::cpu(), skeleton);
  auto gpu_model = load(testing::vulkan(), skeleton);
  auto a = run::generate(*cpu_model, {job(0.3f, 2)}, {false, 1, skeleton})[0];
  auto b = run::generate(*gpu_model, {job(0.3f, 2)}, {false, 1, skeleton})[0];
  auto layout = motion::feature_layout(a.skeleton);
  model::Generator ga(*cpu_model), gb(*gpu_model);
  motion::Motion content = motion::read_bvh(dir_ / "content.bvh");
  auto fa = ga.decode(ga.encode({features_of(content), {70}}, 0, std::vector<uint32_t>(70, 0)), model::one_hot(std::vector<uint32_t>(70, 2), 5));
  auto fb = gb.decode(gb.encode({features_of(content), {70}}, 0, std::vector<uint32_t>(70, 0)), model::one_hot(std::vector<uint32_t>(70, 2), 5));
  for (size_t i = 0; i < fa.size(); ++i) ASSERT_NEAR(fa[i], fb[i], 1e-4) << "feature " << i;
  auto features = motion_features(a, layout);
  for (size_t f = 0; f < a.frame_count; ++f)
    for (size_t k = 0; k < layout.rotation_columns.size(); ++k) {
      size_t col = layout.rotation_columns[k];
      double r = std::hypot(features[f * 132 + 2 * k], features[f * 132 + 2 * k + 1]);
      double d = std::remainder(a.frame(f)[col] - b.frame(f)[col], 360.0);
      ASSERT_LE(std::abs(d), 57.3 * 1e-4 / std::max(r, 1e-3)) << "frame " << f << " channel " << col;
    }
  testing::expect_no_validation_messages();
}

// A model with a temporal window and a residual decoder: both backends generate the same
// motion, clips shorter than the window are generated (their windows clamp to the clip), and
// with the decoder's last layer zero the change is zero: the output is the content itself.
TEST_F(GenerationTest, WindowedResidualModelsMatchOnBothBackendsAndChangeTheContent) {
  model::ModelConfig config;
  config.window = 9;
  config.residual = true;
  const std::string skeleton = chain_clip(1, 0).skeleton.signature();
  motion::write_bvh(chain_clip(3, 7), dir_ / "short.bvh");
  auto make = [&](nn::Backend& backend) {
    auto m = std::make_unique<model::Model>(backend, config);
    m->parameters().initialize(6);
    return m;
  };
  auto cpu_model = make(testing::cpu()), gpu_model = make(testing::vulkan());
  std::vector<run::GenerationJob> jobs = {job(0.3f, 2), {dir_ / "short.bvh", dir_ / "style.bvh", 3, 0.5f, {}}};
  auto a = run::generate(*cpu_model, jobs, {false, 1, skeleton});
  auto b = run::generate(*gpu_model, jobs, {false, 1, skeleton});
  ASSERT_EQ(a[1].frame_count, 3u);
  expect_same_motions(a, b);
  auto layout = motion::feature_layout(a[0].skeleton);
  // The gain scales the change: at 0 the content comes back; at 2, twice the change (in features).
  const motion::Motion content = motion::read_bvh(dir_ / "content.bvh");
  const auto kept = run::generate(*cpu_model, {jobs[0]}, {false, 1, skeleton, 0.0f})[0];
  for (size_t f = 0; f < content.frame_count; ++f)
    for (size_t col : layout.rotation_columns)
      ASSERT_LE(std::abs(std::remainder(kept.frame(f)[col] - content.frame(f)[col], 360.0)), 1e-3) << "gain 0";
  {  // Unless told otherwise, generation takes the gain the model's configuration holds.
    model::ModelConfig quiet = cpu_model->config();
    quiet.gain = 0.0f;
    model::Model quiet_model(testing::cpu(), quiet);
    quiet_model.parameters().write(model::ParameterSet::Slot::Value,
                                   cpu_model->parameters().read(model::ParameterSet::Slot::Value));
    EXPECT_EQ(run::generate(quiet_model, {jobs[0]}, {false, 1, skeleton})[0].values, kept.values);
  }
  {
    model::Generator g(*cpu_model);
    const model::Clips clips{motion_features(content, layout), {uint32_t(content.frame_count)}};
    const auto labels = model::one_hot(std::vector<uint32_t>(content.frame_count, 2), cpu_model->config().labels);
    std::vector<uint32_t> rows(content.frame_count);
    for (uint32_t r = 0; r < rows.size(); ++r) rows[r] = r;
    const auto z = g.encode(clips, 0, std::vector<uint32_t>(content.frame_count, 0));
    const auto once = g.decode(z, labels, &clips, &rows, std::vector<float>(rows.size(), 1.0f)),
               twice = g.decode(z, labels, &clips, &rows, std::vector<float>(rows.size(), 2.0f));
    for (size_t i = 0; i < once.size(); ++i)  // one rounding of each sum: 1e-6 on values below 3
      ASSERT_NEAR(twice[i] - clips.features[i], 2 * (once[i] - clips.features[i]), 1e-5) << "feature " << i;
  }
  model::Model paper(testing::cpu(), model::ModelConfig{});
  paper.parameters().initialize(1);
  EXPECT_THROW(run::generate(paper, {jobs[0]}, {false, 1, skeleton, 2.0f}), std::invalid_argument);
  auto& last = cpu_model->parameters();
  for (const char* name : {"decoder.fc3.weight", "decoder.fc3.bias"}) {
    std::map<std::string, std::vector<float>> values = last.read(model::ParameterSet::Slot::Value);
    std::fill(values[name].begin(), values[name].end(), 0.0f);
    last.write(model::ParameterSet::Slot::Value, values);
  }
  auto unchanged = run::generate(*cpu_model, jobs, {false, 1, skeleton});
  for (size_t f = 0; f < content.frame_count; ++f)
    for (size_t col : layout.rotation_columns)  // through float (cos, sin) and atan2: ~1e-5 degrees
      ASSERT_LE(std::abs(std::remainder(unchanged[0].frame(f)[col] - content.frame(f)[col], 360.0)), 1e-3)
          << "frame " << f << " channel " << col;
  testing::expect_no_validation_messages();
}

// The temporal model (model/temporal.h): a content clip and its label, no style clip needed.
// Both backends give the same motion (features within 1e-4 as above); a clip shorter than the
// model's 32 frames is generated; at gain 0 the content comes back; each clip's frames are its
// own (the same alone as beside another clip); a long clip's pieces are blended as documented.
TEST_F(GenerationTest, TemporalModelsStylizeClipsOfAnyLengthAlikeOnBothBackends) {
  const std::string skeleton = chain_clip(1, 0).skeleton.signature();
  motion::write_bvh(chain_clip(20, 8), dir_ / "short_temporal.bvh");
  auto make = [&](nn::Backend& backend) {
    auto m = std::make_unique<model::Model>(backend, model::ModelConfig::temporal());
    m->parameters().initialize(6);
    return m;
  };
  auto cpu_model = make(testing::cpu()), gpu_model = make(testing::vulkan());
  std::vector<run::GenerationJob> jobs = {job(0.3f, 2), {dir_ / "short_temporal.bvh", dir_ / "style.bvh", 3, 0.3f, {}}};
  auto a = run::generate(*cpu_model, jobs, {false, 1, skeleton});
  auto b = run::generate(*gpu_model, jobs, {false, 1, skeleton});
  ASSERT_EQ(a[0].frame_count, 70u);
  ASSERT_EQ(a[1].frame_count, 20u);
  expect_same_motions(a, b);
  auto layout = motion::feature_layout(a[0].skeleton);
  const motion::Motion content = motion::read_bvh(dir_ / "content.bvh"), short_clip = motion::read_bvh(dir_ / "short_temporal.bvh");
  model::Generator g(*cpu_model);
  // Clips of the given frames each in one style, at gain `gain`.
  auto stylize = [](model::Generator& gen, const model::Clips& clips, const std::vector<uint32_t>& styles, float gain = 1.0f) {
    std::vector<uint32_t> rows;
    for (size_t k = 0; k < clips.frames.size(); ++k) rows.insert(rows.end(), clips.frames[k], styles[k]);
    return gen.stylize(clips, model::one_hot(rows, 5), std::vector<float>(rows.size(), gain));
  };
  const auto content_features = motion_features(content, layout), short_features = motion_features(short_clip, layout);
  const auto alone = stylize(g, {content_features, {70}}, {2});
  EXPECT_EQ(stylize(g, {content_features, {70}}, {2}, 0.0f), content_features);
  model::Clips both{short_features, {20, 70}};
  both.features.insert(both.features.end(), content_features.begin(), content_features.end());
  const auto together = stylize(g, both, {3, 2});
  for (size_t i = 0; i < alone.size(); ++i)  // one rounding of each sum, whatever the chunk: 1e-6
    ASSERT_NEAR(together[short_features.size() + i], alone[i], 1e-6) << "feature " << i;
  // 48 frames are two pieces, from frames 0 and 16: where they overlap, the change is their
  // mean weighted by min(i + 1, 32 - i) at frame i of each piece. With a window of 1 frame a
  // piece reads no frame outside it (a wider window reads its neighbours in the take, as in
  // training), so each is stylised as a clip of its own would be.
  model::ModelConfig one_frame = model::ModelConfig::temporal();
  one_frame.window = 1;
  model::Model narrow(testing::cpu(), one_frame);
  narrow.parameters().initialize(6);
  model::Generator gn(narrow);
  const size_t F = 132;
  auto frames_of = [&](size_t first, size_t count) {
    return std::vector<float>(content_features.begin() + first * F, content_features.begin() + (first + count) * F);
  };
  const auto blended = stylize(gn, {frames_of(0, 48), {48}}, {2});
  const auto first_piece = stylize(gn, {frames_of(0, 32), {32}}, {2}),
             second_piece = stylize(gn, {frames_of(16, 32), {32}}, {2});
  double largest_change = 0;
  for (size_t f = 0; f < 48; ++f)
    for (size_t k = 0; k < F; ++k) {
      const double w0 = f < 32 ? double(std::min(f + 1, 32 - f)) : 0.0;
      const double w1 = f >= 16 ? double(std::min(f - 16 + 1, 32 - (f - 16))) : 0.0;
      const double c0 = f < 32 ? first_piece[f * F + k] - content_features[f * F + k] : 0.0;
      const double c1 = f >= 16 ? second_piece[(f - 16) * F + k] - content_features[f * F + k] : 0.0;
      const double expected = (w0 * c0 + w1 * c1) / (w0 + w1);
      largest_change = std::max(largest_change, std::abs(expected));
      ASSERT_NEAR(blended[f * F + k] - content_features[f * F + k], expected, 1e-6) << "frame " << f << " feature " << k;
    }
  EXPECT_GT(largest_change, 1e-3);  // an initialised model changes the clip
  EXPECT_THROW(stylize(g, {content_features, {70}}, {5}), std::invalid_argument);  // 5 labels: 0..4
  testing::expect_no_validation_messages();
}

// The style-code model (model/style_code.h): a content clip with a style clip's code, or a
// style's stored mean code in its place. Both backends give the same motion (features within
// 1e-4 as above); a clip shorter than its 64-frame pieces is generated (one piece of its own 20
// frames); the stored code of the style clip gives what the clip gives; at gain 0 the content
// comes back; a clip's frames are its own beside another clip. (The pieces are blended by the temporal model's code, tested above.)
TEST_F(GenerationTest, StyleCodeModelsStylizeWithAClipsCodeOrAStoredOneAlikeOnBothBackends) {
  const std::string skeleton = chain_clip(1, 0).skeleton.signature();
  motion::write_bvh(chain_clip(20, 8), dir_ / "short_coded.bvh");
  model::ModelConfig config = model::ModelConfig::style_code();
  config.hidden = {32};
  config.latent = 16;
  auto make = [&](nn::Backend& backend) {
    auto m = std::make_unique<model::Model>(backend, config);
    m->parameters().initialize(6);
    return m;
  };
  auto cpu_model = make(testing::cpu()), gpu_model = make(testing::vulkan());
  std::vector<run::GenerationJob> jobs = {job(0.3f, 2), {dir_ / "short_coded.bvh", dir_ / "style.bvh", 3, 0.3f, {}}};
  auto a = run::generate(*cpu_model, jobs, {false, 1, skeleton});
  auto b = run::generate(*gpu_model, jobs, {false, 1, skeleton});
  ASSERT_EQ(a[0].frame_count, 70u);
  ASSERT_EQ(a[1].frame_count, 20u);
  expect_same_motions(a, b);
  // The style clip's code stored as style 3's mean code stands for the clip.
  model::Generator g(*cpu_model);
  const auto code = g.style_codes({features_of(motion::read_bvh(dir_ / "style.bvh")), {45}});
  ASSERT_EQ(code.size(), config.latent);
  // The frame model's calls are refused by name: it has no frame encoder to read.
  try {
    g.encode({features_of(motion::read_bvh(dir_ / "style.bvh")), {45}}, 0, std::vector<uint32_t>(45, 0));
    ADD_FAILURE() << "a style-code model encoded frames";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("encode: a style-code model has no frame encoder or decoder"), std::string::npos)
        << e.what();
  }
  run::GenerationSettings settings{false, 1, skeleton};
  settings.style_statistics.assign(config.styles.size() * 2 * config.latent, 0.25f);
  std::copy(code.begin(), code.end(), settings.style_statistics.begin() + 3 * 2 * config.latent);
  auto without_clip = job(0.3f, 3);
  without_clip.style.clear();
  const auto stored = run::generate(*cpu_model, {without_clip}, settings);
  expect_same_motions(stored, run::generate(*cpu_model, {job(0.3f, 3)}, settings));
  without_clip.emotion = 2;  // another style's code, another motion
  EXPECT_NE(run::generate(*cpu_model, {without_clip}, settings)[0].values, stored[0].values);
  // Gain 0, and a clip beside another.
  const auto content = features_of(motion::read_bvh(dir_ / "content.bvh")), short_clip = features_of(motion::read_bvh(dir_ / "short_coded.bvh"));
  auto codes_for = [&](size_t rows) {
    std::vector<float> codes;
    for (size_t r = 0; r < rows; ++r) codes.insert(codes.end(), code.begin(), code.end());
    return codes;
  };
  EXPECT_EQ(g.stylize_with_codes({content, {70}}, codes_for(70), std::vector<float>(70, 0.0f)), content);
  const auto alone = g.stylize_with_codes({content, {70}}, codes_for(70), std::vector<float>(70, 1.0f));
  model::Clips both{short_clip, {20, 70}};
  both.features.insert(both.features.end(), content.begin(), content.end());
  const auto together = g.stylize_with_codes(both, codes_for(90), std::vector<float>(90, 1.0f));
  double largest_change = 0;
  for (size_t i = 0; i < alone.size(); ++i) {  // one rounding of each sum, whatever the chunk: 1e-6
    ASSERT_NEAR(together[short_clip.size() + i], alone[i], 1e-6) << "feature " << i;
    largest_change = std::max(largest_change, double(std::abs(alone[i] - content[i])));
  }
  EXPECT_GT(largest_change, 1e-3);  // an initialised model changes the clip
  EXPECT_THROW(g.stylize_with_codes({content, {70}}, codes_for(69), std::vector<float>(70, 1.0f)), std::invalid_argument);
  // With change scales, each feature's change is the unscaled model's times its scale: features
  // the data never moves (scale 0) stay exactly as they are.
  model::ModelConfig scaled = config;
  scaled.change_scales.assign(132, 1.0f);
  for (uint32_t f : {0, 1, 7}) scaled.change_scales[f] = 0.0f;
  scaled.change_scales[3] = 0.25f;
  scaled.change_scales[4] = 3.0f;
  for (nn::Backend* backend : std::initializer_list<nn::Backend*>{&testing::cpu(), &testing::vulkan()}) {
    model::Model plain(*backend, config), held(*backend, scaled);
    plain.parameters().initialize(6);
    held.parameters().initialize(6);
    model::Generator gp(plain), gh(held);
    const auto unscaled = gp.stylize_with_codes({content, {70}}, codes_for(70), std::vector<float>(70, 1.0f));
    const auto out = gh.stylize_with_codes({content, {70}}, codes_for(70), std::vector<float>(70, 1.0f));
    double moved = 0;
    for (size_t r = 0; r < 70; ++r)
      for (uint32_t f = 0; f < 132; ++f) {
        const size_t i = r * 132 + f;
        const float s = scaled.change_scales[f];
        if (s == 0.0f) {
          ASSERT_EQ(out[i], content[i]) << backend->describe() << " frame " << r << " feature " << f;
        }
        // One rounding of the product and of each sum (features within 1 of 0): 1e-6.
        ASSERT_NEAR(out[i] - content[i], s * (unscaled[i] - content[i]), 1e-6) << backend->describe() << " frame " << r << " feature " << f;
        if (f == 3 || f == 4) moved = std::max(moved, double(std::abs(out[i] - content[i])));
      }
    EXPECT_GT(moved, 1e-3) << backend->describe();
  }
  // In standardised units (feature means and spreads): the codes are those of the standardised
  // clip, and the change is the spreads times the change written to it.
  model::ModelConfig standard = config;
  standard.feature_means.resize(132);
  standard.feature_spreads.resize(132);
  for (uint32_t f = 0; f < 132; ++f) standard.feature_means[f] = 0.1f * float(f % 5), standard.feature_spreads[f] = 0.05f + 0.01f * float(f % 7);
  model::Model in_units(testing::cpu(), standard);
  in_units.parameters().initialize(6);
  model::Generator gu(in_units);
  const std::vector<float> z = model::standardized_features(standard, content);
  for (size_t i : {size_t(0), size_t(133), z.size() - 1})
    ASSERT_FLOAT_EQ(z[i], (content[i] - standard.feature_means[i % 132]) / standard.feature_spreads[i % 132]);
  EXPECT_EQ(gu.style_codes({content, {70}}), g.style_codes({z, {70}}));
  const auto in_z = g.stylize_with_codes({z, {70}}, codes_for(70), std::vector<float>(70, 1.0f));
  const auto in_features = gu.stylize_with_codes({content, {70}}, codes_for(70), std::vector<float>(70, 1.0f));
  for (size_t i = 0; i < content.size(); ++i)  // one more rounding of the product: 1e-6
    ASSERT_NEAR(in_features[i] - content[i], standard.feature_spreads[i % 132] * (in_z[i] - z[i]), 1e-6) << "value " << i;
  testing::expect_no_validation_messages();
}

// A long clip (200,000 frames, about 1.9 hours at 30 fps) goes through the chunked encoder and
// decoder and one AdaIN over all its frames, and matches Eigen frame for frame. In the pass that
// imitates a discrete GPU only (it takes a while; the other pass shares its code paths).
TEST_F(GenerationTest, AClipOf200000FramesIsGenerated) {
  if (const char* memory = std::getenv("EMOVAE_VK_MEMORY"); !memory || std::string(memory) != "discrete")
    GTEST_SKIP() << "runs in the pass that imitates a discrete GPU";
  std::string skeleton;
  auto gpu_model = load(testing::vulkan(), skeleton);
  auto cpu_model = load(testing::cpu(), skeleton);
  motion::write_bvh(chain_clip(200000, 9), dir_ / "long.bvh");
  const run::GenerationJob long_job{dir_ / "long.bvh", dir_ / "style.bvh", 2, 0.3f, {}};
  auto a = run::generate(*cpu_model, {long_job}, {false, 1, skeleton})[0];
  auto b = run::generate(*gpu_model, {long_job}, {false, 1, skeleton})[0];
  ASSERT_EQ(b.frame_count, 200000u);
  auto layout = motion::feature_layout(a.skeleton);
  auto features = motion_features(a, layout);
  for (size_t f = 0; f < a.frame_count; f += 997)
    for (size_t k = 0; k < layout.rotation_columns.size(); ++k) {
      const size_t col = layout.rotation_columns[k];
      const double r = std::hypot(features[f * 132 + 2 * k], features[f * 132 + 2 * k + 1]);
      ASSERT_LE(std::abs(std::remainder(a.frame(f)[col] - b.frame(f)[col], 360.0)), 57.3 * 1e-4 / std::max(r, 1e-3))
          << "frame " << f << " channel " << col;
    }
  fs::remove(dir_ / "long.bvh");
  testing::expect_no_validation_messages();
}

TEST_F(GenerationTest, OutputKeepsTheContentHierarchyTimeAndRootPathAndReadsBack) {
  std::string skeleton;
  auto model = load(testing::cpu(), skeleton);
  run::generate(*model, {job(0.3f, 2, "out.bvh")}, {false, 1, skeleton});
  motion::Motion content = motion::read_bvh(dir_ / "content.bvh");
  motion::Motion out = motion::read_bvh(dir_ / "out.bvh");
  EXPECT_TRUE(out.skeleton.same_layout(content.skeleton));
  EXPECT_EQ(out.frame_count, content.frame_count);
  EXPECT_EQ(out.frame_time, content.frame_time);
  auto layout = motion::feature_layout(content.skeleton);
  for (size_t f = 0; f < out.frame_count; ++f)
    for (size_t col : layout.position_columns) ASSERT_EQ(out.frame(f)[col], content.frame(f)[col]);
}

TEST_F(GenerationTest, SamplingIsSeededAndDiffersFromTheMeans) {
  std::string skeleton;
  auto model = load(testing::cpu(), skeleton);
  auto means = run::generate(*model, {job(0.3f, 1)}, {false, 1, skeleton})[0];
  auto s1 = run::generate(*model, {job(0.3f, 1)}, {true, 7, skeleton})[0];
  auto s2 = run::generate(*model, {job(0.3f, 1)}, {true, 7, skeleton})[0];
  auto s3 = run::generate(*model, {job(0.3f, 1)}, {true, 8, skeleton})[0];
  EXPECT_EQ(s1.values, s2.values);
  EXPECT_NE(s1.values, s3.values);
  EXPECT_NE(s1.values, means.values);
}

// A long-lived process that generates again and again (a server) holds no more backend memory
// after the tenth call than after the first: each call frees its plans and tensors.
TEST_F(GenerationTest, RepeatedGenerationHoldsNoMoreMemory) {
  for (nn::Backend* backend : {static_cast<nn::Backend*>(&testing::cpu()), static_cast<nn::Backend*>(&testing::vulkan())}) {
    std::string skeleton;
    auto model = load(*backend, skeleton);
    const size_t with_model = backend->live_tensors();
    run::generate(*model, {job(0.3f, 1)}, {false, 1, skeleton});
    EXPECT_EQ(backend->live_tensors(), with_model) << backend->describe();
    for (int i = 0; i < 9; ++i) run::generate(*model, {job(0.3f, 1), job(0.5f, 2)}, {true, uint64_t(i), skeleton});
    EXPECT_EQ(backend->live_tensors(), with_model) << backend->describe();
    model.reset();
    EXPECT_EQ(backend->live_tensors(), with_model - 4) << "the model's four parameter arenas";
  }
}

// An emotion without a style clip is mixed with the statistics the model stores for it: set to
// one style clip's own statistics, they give that clip's motion (AdaIN over the two rows that
// stand for them takes the same mean and deviation), on both backends.
TEST_F(GenerationTest, StoredStyleStatisticsStandForAStyleClip) {
  for (nn::Backend* backend : std::initializer_list<nn::Backend*>{&testing::cpu(), &testing::vulkan()}) {
    std::string skeleton;
    auto model = load(*backend, skeleton);
    const auto& c = model->config();
    model::Generator g(*model);
    const auto style = g.encode({features_of(motion::read_bvh(dir_ / "style.bvh")), {45}}, 1, std::vector<uint32_t>(45, 3));
    const auto stats = run::latent_statistics(style, c.latent);
    run::GenerationSettings settings{false, 1, skeleton};
    settings.style_statistics.assign(c.styles.size() * 2 * c.latent, 0.5f);
    for (size_t i = 0; i < stats.size(); ++i) settings.style_statistics[3 * 2 * c.latent + i] = float(stats[i]);
    auto without_clip = job(0.8f, 3);
    without_clip.style.clear();
    const auto stored = run::generate(*model, {without_clip}, settings);
    const auto from_clip = run::generate(*model, {job(0.8f, 3)}, settings);
    expect_same_motions(stored, from_clip);
    // Another style's statistics give another motion.
    without_clip.emotion = 2;
    EXPECT_NE(run::generate(*model, {without_clip}, settings)[0].values, stored[0].values);
  }
  emovae::testing::expect_no_validation_messages();
}

// Emotion along the clip (run/emotion_track.h): the conditioning is blended frame by frame.
// One key is the plain emotion; a key's frames before the next key's span are that emotion's
// own; halfway between two keys of one emotion the gain is the mean of theirs, and between two
// style clips the frame is the one that the mean of their AdaIN statistics (mean, deviation)
// gives; the neutral style is the content as it is; both backends agree.
TEST_F(GenerationTest, EmotionAlongTheClipBlendsTheConditioningFrameByFrame) {
  model::ModelConfig config;
  config.residual = true;
  const std::string skeleton = chain_clip(1, 0).skeleton.signature();
  motion::write_bvh(chain_clip(45, 9), dir_ / "style_b.bvh");
  const motion::Motion content = motion::read_bvh(dir_ / "content.bvh");  // 70 frames at 1/30 s
  const auto layout = motion::feature_layout(content.skeleton);
  std::vector<std::vector<motion::Motion>> by_backend;
  for (nn::Backend* backend : std::initializer_list<nn::Backend*>{&testing::cpu(), &testing::vulkan()}) {
    model::Model model(*backend, config);
    model.parameters().initialize(6);
    const uint32_t L = config.latent;
    run::GenerationSettings settings{false, 1, skeleton};
    settings.style_statistics.resize(config.styles.size() * 2 * L);  // made-up ones, a different style each
    for (size_t k = 0; k < config.styles.size(); ++k)
      for (uint32_t i = 0; i < L; ++i) {
        settings.style_statistics[k * 2 * L + i] = 0.3f * float(k) - 0.2f * float(i);
        settings.style_statistics[k * 2 * L + L + i] = 0.5f + 0.4f * float(k) + 0.1f * float(i);
      }
    auto plain = [&](uint32_t emotion, std::optional<float> gain = std::nullopt) {
      run::GenerationJob j{dir_ / "content.bvh", {}, emotion, 0.8f, {}};
      auto s = settings;
      s.gain = gain;
      return run::generate(model, {j}, s)[0];
    };
    auto along = [&](std::vector<run::StyleKey<fs::path>> keys) {
      run::GenerationJob j{dir_ / "content.bvh", {}, 0, 0.8f, {}};
      j.track = std::move(keys);
      return run::generate(model, {j}, settings)[0];
    };
    const motion::Motion sad = plain(3), happy = plain(2);
    EXPECT_EQ(along({{0.0, {}, 3, std::nullopt}}).values, sad.values) << "one key";
    EXPECT_EQ(along({{1.0, {}, 3, std::nullopt}}).values, sad.values) << "one key, held before it";
    // happy up to 0.5 s (frame 15), sad from 1.5 s (frame 45): those frames are each emotion's own.
    const motion::Motion both = along({{0.5, {}, 2, std::nullopt}, {1.5, {}, 3, std::nullopt}});
    const size_t C = content.skeleton.channel_count();
    for (size_t f = 0; f < 70; ++f) {
      if (f > 15 && f < 45) continue;
      const motion::Motion& own = f <= 15 ? happy : sad;
      for (size_t k = 0; k < C; ++k) ASSERT_EQ(both.frame(f)[k], own.frame(f)[k]) << "frame " << f << " channel " << k;
    }
    EXPECT_NE(std::vector<double>(both.frame(30), both.frame(30) + C), std::vector<double>(sad.frame(30), sad.frame(30) + C));
    // Intensity 1 at 0.5 s, 3 at 1.5 s: at 1 s (frame 30) the change is added twice.
    const auto twice = motion_features(plain(3, 2.0f), layout);
    const auto ramp = motion_features(along({{0.5, {}, 3, 1.0f}, {1.5, {}, 3, 3.0f}}), layout);
    for (size_t k = 0; k < 132; ++k) ASSERT_NEAR(ramp[30 * 132 + k], twice[30 * 132 + k], 1e-5) << "feature " << k;
    // Two style clips of one emotion: halfway, their statistics' mean. AdaIN's deviation is
    // sqrt(variance + eps) on the style's side, so the mean deviation d stands as variance d^2 - eps.
    model::Generator g(model);
    auto stats_of = [&](const char* file) {
      const motion::Motion m = motion::read_bvh(dir_ / file);
      return run::latent_statistics(g.encode({features_of(m), {uint32_t(m.frame_count)}}, 1,
                                             std::vector<uint32_t>(m.frame_count, 3)), L);
    };
    const auto a = stats_of("style.bvh"), b = stats_of("style_b.bvh");
    run::GenerationSettings midway = settings;
    const double eps = config.adain_epsilon;
    for (uint32_t i = 0; i < L; ++i) {
      const double deviation = (std::sqrt(a[L + i] + eps) + std::sqrt(b[L + i] + eps)) / 2;
      midway.style_statistics[3 * 2 * L + i] = float((a[i] + b[i]) / 2);
      midway.style_statistics[3 * 2 * L + L + i] = float(deviation * deviation - eps);
    }
    run::GenerationJob clips{dir_ / "content.bvh", {}, 0, 0.8f, {}};
    clips.track = {{0.5, dir_ / "style.bvh", 3, std::nullopt}, {1.5, dir_ / "style_b.bvh", 3, std::nullopt}};
    const auto blended = motion_features(run::generate(model, {clips}, settings)[0], layout);
    run::GenerationJob mean_style{dir_ / "content.bvh", {}, 3, 0.8f, {}};
    const auto expected = motion_features(run::generate(model, {mean_style}, midway)[0], layout);
    for (size_t k = 0; k < 132; ++k) ASSERT_NEAR(blended[30 * 132 + k], expected[30 * 132 + k], 1e-4) << "feature " << k;
    // normal, then sad from 1.5 s: the first frame is the content (its features' rounding only).
    const motion::Motion calm = along({{0.0, {}, 0, std::nullopt}, {1.5, {}, 3, std::nullopt}});
    for (size_t col : layout.rotation_columns)
      ASSERT_LE(std::abs(std::remainder(calm.frame(0)[col] - content.frame(0)[col], 360.0)), 1e-3) << "channel " << col;
    for (size_t k = 0; k < C; ++k) ASSERT_EQ(calm.frame(69)[k], sad.frame(69)[k]) << "channel " << k;
    // Per-frame weights over the styles: one-hot sad everywhere is sad; a row that does not sum to 1 is refused.
    run::ClipPair weighted{0, run::kNoStyleClip, 0, 0.8f};
    weighted.style_weights.assign(70 * config.styles.size(), 0.0f);
    for (size_t f = 0; f < 70; ++f) weighted.style_weights[f * config.styles.size() + 3] = 1.0f;
    EXPECT_EQ(run::generate(model, {content}, {"content"}, {weighted}, settings)[0].values, sad.values);
    weighted.style_weights[7 * config.styles.size() + 2] = 0.5f;
    try {
      run::generate(model, {content}, {"content"}, {weighted}, settings);
      ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("frame 7's weights sum to 1.5"), std::string::npos) << e.what();
    }
    // The neutral style takes no intensity: it is the content as it is.
    try {
      along({{0.0, {}, 0, 0.5f}, {1.0, {}, 3, std::nullopt}});
      ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("the neutral style 'normal' is the content as it is"), std::string::npos) << e.what();
    }
    by_backend.push_back({both, calm, along({{0.5, {}, 2, 0.5f}, {1.5, dir_ / "style.bvh", 3, std::nullopt}})});
  }
  expect_same_motions(by_backend[0], by_backend[1]);
  testing::expect_no_validation_messages();
}

// The temporal model blends its labels and gains frame by frame too: one key is the plain
// emotion, and a track gives the same motion on both backends.
TEST_F(GenerationTest, TemporalModelsTakeEmotionsAlongTheClip) {
  const std::string skeleton = chain_clip(1, 0).skeleton.signature();
  std::vector<std::vector<motion::Motion>> by_backend;
  for (nn::Backend* backend : std::initializer_list<nn::Backend*>{&testing::cpu(), &testing::vulkan()}) {
    model::Model model(*backend, model::ModelConfig::temporal());
    model.parameters().initialize(6);
    run::GenerationJob plain{dir_ / "content.bvh", {}, 3, 0.3f, {}}, one = plain, two = plain;
    one.track = {{0.0, {}, 3, std::nullopt}};
    two.track = {{0.5, {}, 2, std::nullopt}, {1.5, {}, 3, 2.0f}};
    const auto out = run::generate(model, {plain, one, two}, {false, 1, skeleton});
    EXPECT_EQ(out[1].values, out[0].values);
    EXPECT_NE(out[2].values, out[0].values);
    by_backend.push_back({out[2]});
  }
  expect_same_motions(by_backend[0], by_backend[1]);
  testing::expect_no_validation_messages();
}

// The command line's and Python's tracks: "name[*intensity]@seconds,...", refused by key.
TEST(EmotionTrack, ParsesKeysAndRefusesBadOnesByName) {
  const auto keys = run::parse_track("normal@0, sad@1.5,happy*0.5@4", "--emotion");
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys[1].name, "sad");
  EXPECT_EQ(keys[1].seconds, 1.5);
  EXPECT_FALSE(keys[1].intensity);
  EXPECT_EQ(keys[2].intensity, 0.5f);
  EXPECT_EQ(run::parse_track("sad", "--emotion").size(), 1u);
  EXPECT_EQ(run::parse_track("clips/a@b.bvh@2", "--style")[0].name, "clips/a@b.bvh");  // the last '@' is the time's
  EXPECT_FALSE(run::is_track("sad"));
  EXPECT_TRUE(run::is_track("sad@0"));
  auto refused = [](const std::string& text, const std::string& words) {
    try {
      run::parse_track(text, "--emotion");
      ADD_FAILURE() << text << ": no error, expected " << words;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused("sad@2,happy@1", "--emotion: key 2 (happy@1.000000): keys go in time order, each after the one before (key 1 is at 2.000000 s)");
  refused("sad@1,happy@1", "keys go in time order");
  refused("sad@-1", "key 1 (sad@-1.000000): expected a time of 0 s or more");
  refused("happy*11@0", "key 1 (happy*11.000000@0.000000): expected an intensity in [0, 10]");
  refused("happy*-1@0", "expected an intensity in [0, 10]");
  refused("sad@soon", "--emotion: key 1 'sad@soon': expected a time in seconds after '@'");
  refused("sad*much@1", "expected an intensity after '*'");
  refused("sad,happy@1", "key 1 'sad': expected name[*intensity]@seconds");
  refused("@1", "expected an emotion or a style clip");
  const data::StyleNames styles{"normal", "angry", "happy", "sad", "tired"};
  EXPECT_EQ(run::key_emotions(keys, styles, "--emotion"), (std::vector<uint32_t>{0, 3, 2}));
  try {
    run::key_emotions(run::parse_track("sad@0,joyful@1", "--emotion"), styles, "--emotion");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--emotion: key 2 (joyful@1.000000): unknown style 'joyful'"), std::string::npos)
        << e.what();
  }
  // Weights: held before the first key and after the last, linear between.
  const auto w = run::key_weights({1.0, 2.0}, 5, 0.5);
  EXPECT_EQ(w, (std::vector<float>{1, 0, 1, 0, 1, 0, 0.5f, 0.5f, 0, 1}));
}

TEST_F(GenerationTest, BadInputIsRefusedAndLeavesNoFile) {
  std::string skeleton;
  auto model = load(testing::cpu(), skeleton);
  auto expect_refused = [&](run::GenerationJob j, const std::string& words) {
    try {
      run::generate(*model, {j}, {false, 1, skeleton});
      ADD_FAILURE() << "no error, expected " << words;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir_ / "refused.bvh"));
  };
  auto j = job(0.3f, 2, "refused.bvh");
  j.style = dir_ / "other_skeleton.bvh";
  expect_refused(j, "other_skeleton.bvh: another skeleton than the model was trained on: 21 joints, the model expects 22");
  expect_refused(job(1.5f, 2, "refused.bvh"), "alpha must lie in [0, 1]");
  expect_refused(job(-0.1f, 2, "refused.bvh"), "alpha must lie in [0, 1]");
  expect_refused(job(0.3f, 9, "refused.bvh"), "style index 9 is not one of the model's 5 labels");
  // No style clip, and a checkpoint that stores no statistics (written before they were).
  auto no_style = job(0.3f, 3, "refused.bvh");
  no_style.style.clear();
  expect_refused(no_style, "the model stores no style statistics (its checkpoint was written before they were stored): "
                           "train it again, or give a style clip (--style)");
  EXPECT_THROW(model::ModelConfig{}.style_index("joyful"), std::invalid_argument);
  model::Model evaluator(testing::cpu(), run::checkpoint_config(dir_ / "evaluator.safetensors"));
  run::load_checkpoint(dir_ / "evaluator.safetensors", evaluator);
  try {
    run::generate(evaluator, {job(0.3f, 2, "refused.bvh")}, {});
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("needs a style-transfer model"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "refused.bvh"));
}

TEST(BatchPlanTest, ReadsPairsAndNamesTheLineAndFieldOfBadOnes) {
  const fs::path dir = fs::temp_directory_path() / ("emovae_plan_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto plan = [&](const std::string& text) {
    std::ofstream(dir / "plan.csv") << text;
    return dir / "plan.csv";
  };
  auto jobs = run::read_batch_plan(plan("content,style,emotion,alpha,out\na.bvh,dataset-1_walk_sad_001.bvh,,,\n"
                                        "a.bvh,b.bvh,happy,0.5,x.bvh\n"),
                                   "outdir", 0.3f, "", data::paper_styles());
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].emotion, 3u);  // sad, from the style's file name
  EXPECT_EQ(jobs[0].alpha, 0.3f);  // the default
  EXPECT_EQ(jobs[1].emotion, 2u);  // happy
  EXPECT_EQ(jobs[1].alpha, 0.5f);
  EXPECT_EQ(jobs[1].out, fs::path("outdir") / "x.bvh");
  EXPECT_EQ(jobs[1].content, dir / "a.bvh");  // relative to the plan's folder
  auto expect_error = [&](const std::string& text, const std::string& words) {
    try {
      run::read_batch_plan(plan(text), "outdir", 0.3f, "", data::paper_styles());
      ADD_FAILURE() << "no error, expected " << words;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  // No style clip: the row's emotion (or the command's) names the style the model stores.
  jobs = run::read_batch_plan(plan("content,emotion\na.bvh,sad\na.bvh,\n"), "outdir", 0.3f, "tired", data::paper_styles());
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_TRUE(jobs[0].style.empty());
  EXPECT_EQ(jobs[0].emotion, 3u);
  EXPECT_EQ(jobs[1].emotion, 4u);  // tired, the command's --emotion
  EXPECT_EQ(jobs[0].out, fs::path("outdir") / "a__sad_2.bvh");
  expect_error("style,emotion\nb.bvh,sad\n", "plan.csv:1: the header must name columns content and style, or content and emotion");
  expect_error("content,style,emotion\na.bvh,,\n", "plan.csv:2: field style: expected a BVH file, or an emotion in field emotion");
  expect_error("content,style,alpha\na.bvh,b.bvh\n", "plan.csv:2: expected 3 fields");
  expect_error("content,style,emotion\na.bvh,b.bvh,sad\na.bvh,b.bvh,joyful\n", "plan.csv:3: field emotion: unknown style 'joyful': the model is conditioned on angry, happy, sad, tired (neutral: normal)");
  expect_error("content,style,emotion,alpha\na.bvh,b.bvh,sad,1.5\n", "plan.csv:2: field alpha: expected a number in [0, 1]");
  expect_error("content,style\na.bvh,b.bvh\n", "plan.csv:2: the style of");
  expect_error("content,style\n", "lists no pairs");
  fs::remove_all(dir);
}

TEST(StyleFromName, ReadsTheDataSetSchemeAgainstTheModelsStyles) {
  const auto& paper = data::paper_styles();
  EXPECT_EQ(run::style_from_name("x/dataset-1_walk-back_sad_003.bvh", paper), std::optional<uint32_t>(3));
  EXPECT_EQ(run::style_from_name("x/dataset-1_walk_not-confident_003.bvh", paper), std::nullopt);
  EXPECT_EQ(run::style_from_name("walk.bvh", paper), std::nullopt);
  // A model of Bandai-Namco-2's styles reads its own labels, and not the paper's.
  const data::StyleNames bn2{"normal", "active", "elderly"};
  EXPECT_EQ(run::style_from_name("x/dataset-2_run_elderly_017.bvh", bn2), std::optional<uint32_t>(2));
  EXPECT_EQ(run::style_from_name("x/dataset-1_walk-back_sad_003.bvh", bn2), std::nullopt);
}

}  // namespace
}  // namespace emovae
