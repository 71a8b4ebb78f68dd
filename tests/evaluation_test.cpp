// The clip classifiers on clips whose classes differ in how they move, and the whole
// evaluation on the real data set with briefly trained models.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "host/eval/classifier.h"
#include "host/eval/evaluation.h"
#include "host/eval/protocol.h"
#include "host/eval/sweep.h"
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

// The second recognizer, on the same clips: k nearest neighbours also tell the motions apart,
// and fall to about chance on labels without signal.
TEST(ClassifierTest, NeighboursSeeMotionToo) {
  std::vector<Eigen::MatrixXd> clips, same;
  std::vector<int> labels, groups;
  for (int g = 0; g < 5; ++g)
    for (int k = 0; k < 3; ++k) {
      clips.push_back(window_descriptors(oscillating_clip(k, 120, uint32_t(10 * g + k)), 120, 4));
      same.push_back(window_descriptors(oscillating_clip(0, 120, uint32_t(200 + 10 * g + k)), 120, 4));
      labels.push_back(k);
      groups.push_back(g);
    }
  EXPECT_GE(cross_validate<NeighbourClassifier>(clips, labels, groups, 3).clip_accuracy, 0.9);
  std::vector<int> shuffled = {0, 1, 2, 2, 0, 1, 1, 2, 0, 0, 2, 1, 2, 1, 0};
  EXPECT_LE(cross_validate<NeighbourClassifier>(same, shuffled, groups, 3).clip_accuracy, 0.6);
}

// A body of hips and two legs walking in place: the pose descriptors do not change when the
// whole clip is turned about the vertical axis and moved, and change when a leg moves more.
motion::Motion legs_clip(double heading, double shift, double swing) {
  motion::Motion m;
  auto joint = [&](const std::string& name, int parent, glm::dvec3 offset) {
    motion::Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    j.channels = {motion::Channel::Xposition, motion::Channel::Yposition, motion::Channel::Zposition,
                  motion::Channel::Zrotation, motion::Channel::Xrotation, motion::Channel::Yrotation};
    j.first_channel = m.skeleton.joints.size() * 6;
    m.skeleton.joints.push_back(j);
  };
  joint("Hips", -1, {0, 90, 0});
  joint("UpperLeg_L", 0, {10, 0, 0});
  joint("LowerLeg_L", 1, {0, -45, 0});
  joint("UpperLeg_R", 0, {-10, 0, 0});
  joint("LowerLeg_R", 3, {0, -45, 0});
  m.frame_count = 40;
  for (size_t f = 0; f < m.frame_count; ++f) {
    const double phase = std::sin(0.3 * double(f)) * swing;
    m.values.insert(m.values.end(), {shift, 90, 0, 0, 0, heading});  // hips: turned by `heading` about Y
    m.values.insert(m.values.end(), {10, 0, 0, 0, phase, 0});
    m.values.insert(m.values.end(), {0, -45, 0, 0, 0, 0});
    m.values.insert(m.values.end(), {-10, 0, 0, 0, -phase, 0});
    m.values.insert(m.values.end(), {0, -45, 0, 0, 0, 0});
  }
  return m;
}

TEST(RecognizerTest, PoseDescriptorsIgnoreWhereTheBodyStandsAndFaces) {
  const Eigen::MatrixXd base = pose_descriptors(legs_clip(0, 0, 30));
  const Eigen::MatrixXd turned = pose_descriptors(legs_clip(70, 250, 30));
  ASSERT_EQ(base.rows(), turned.rows());
  EXPECT_LT((base - turned).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT((base - pose_descriptors(legs_clip(0, 0, 45))).cwiseAbs().maxCoeff(), 1.0);
}

TEST(ScoresTest, FiguresCountBothOnlyWhereEmotionAndContentAreRecognisedTogether) {
  std::vector<ClipScore> clips(4);
  clips[0].emotion = 1;
  clips[0].emotion_hit = {true, false};
  clips[0].content_hit = {true, true};
  clips[1].emotion = 1;
  clips[1].emotion_hit = {true, true};
  clips[1].content_hit = {false, true};
  clips[2].emotion = 3;
  clips[2].emotion_hit = {false, true};
  clips[2].content_hit = {true, true};
  clips[3].emotion = 3;
  clips[3].closeness = 4;
  for (auto& c : clips) c.fid = 1;
  clips[0].frame_change = 1.5;  // clip 1 has none (an older sweep's score file): the mean of those measured
  clips[2].content_frame_change = 0.5;
  clips[3].content_frame_change = 1.5;
  const Figures f = summarize(clips, 4);
  EXPECT_EQ(f.frame_change[0], 1.5);
  EXPECT_TRUE(std::isnan(f.frame_change[2]));
  EXPECT_EQ(f.content_frame_change[2], 1.0);
  ASSERT_EQ(f.clips.size(), 4u);
  EXPECT_EQ(f.clips[0], 2u);
  EXPECT_EQ(f.emotion[0][0], 1.0);
  EXPECT_EQ(f.content[0][0], 0.5);
  EXPECT_EQ(f.both[0][0], 0.5);
  EXPECT_EQ(f.both[1][0], 0.5);
  EXPECT_EQ(f.both[1][2], 0.5);
  EXPECT_EQ(f.closeness[2], 2.0);
  EXPECT_EQ(f.clips[1], 0u);
  const Spread s = spread({0.2, 0.5, 0.3});
  EXPECT_DOUBLE_EQ(s.mean, 1.0 / 3);
  EXPECT_EQ(s.low, 0.2);
  EXPECT_EQ(s.high, 0.5);
}

TEST(ScoresTest, FrameChangeIsTheMeanChangePerFrameOnTheCircle) {
  motion::Motion still = legs_clip(0, 0, 0);
  EXPECT_EQ(frame_change(still), 0.0);
  // Every rotation channel 0.5 degrees further each frame; then each one crossing +-180 by 1 degree.
  motion::Motion turning = still, crossing = still;
  for (size_t f = 0; f < still.frame_count; ++f)
    for (const auto& joint : still.skeleton.joints)
      for (size_t c = 3; c < 6; ++c) {
        turning.frame(f)[joint.first_channel + c] += 0.5 * double(f);
        crossing.frame(f)[joint.first_channel + c] = f % 2 ? -179.5 : 179.5;
      }
  EXPECT_NEAR(frame_change(turning), 0.5, 1e-12);
  EXPECT_NEAR(frame_change(crossing), 1.0, 1e-12);
  still.frame_count = 1;
  still.values.resize(still.skeleton.channel_count());
  EXPECT_EQ(frame_change(still), 0.0);
}

TEST(ScoresTest, ClosenessTakesAnglesOnTheCircleAndAlignsTakesInTime) {
  motion::Motion a = legs_clip(0, 0, 30), b = a;
  EXPECT_EQ(closeness(a, b), 0.0);
  for (size_t f = 0; f < b.frame_count; ++f) b.frame(f)[5] += 360.0;  // the same heading, written another way
  EXPECT_LT(closeness(a, b), 1e-9);
  // A take at half speed, aligned: the same angles at the matched frames.
  motion::Motion slow = a;
  slow.frame_count = 2 * a.frame_count - 1;
  slow.values.clear();
  const size_t channels = a.skeleton.channel_count();
  for (size_t f = 0; f < slow.frame_count; ++f)
    for (size_t c = 0; c < channels; ++c) {
      const double t = 0.5 * double(f);
      const size_t lo = size_t(t), hi = std::min(lo + 1, a.frame_count - 1);
      slow.values.push_back(a.frame(lo)[c] + (t - double(lo)) * (a.frame(hi)[c] - a.frame(lo)[c]));
    }
  EXPECT_LT(aligned_closeness(a, slow), 1e-9);
}

// The whole evaluation on the real data set with briefly trained models: the paper's table,
// both recognizers, the references, the held-out folds, and the report files.
// A sweep variant that generates without foot contact uses the trained models of the one it is
// made from, with its gain; feet takes on or off, and anything else is refused by name.
TEST(SweepVariants, FeetOffGeneratesWithAnotherVariantsModels) {
  const auto v = parse_variants({kDefaultVariant, std::string("no-feet:from=") + kDefaultVariant + ",feet=off"});
  ASSERT_EQ(v.size(), 2u);
  EXPECT_TRUE(v[0].foot_contact);
  EXPECT_TRUE(v[0].generation().foot_contact);
  EXPECT_FALSE(v[1].foot_contact);
  EXPECT_FALSE(v[1].generation().foot_contact);
  EXPECT_EQ(v[1].trained_under(), v[0].trained_under());
  EXPECT_EQ(v[1].generation().gain, v[0].generation().gain);
  try {
    parse_variants({"x:feet=maybe"});
    FAIL() << "feet=maybe was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("field 'feet=maybe': expected on or off"), std::string::npos) << e.what();
  }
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
  ASSERT_EQ(data.styles, data::paper_styles());  // Bandai-Namco-1's default: the paper's
  const RealClips real(index, data.styles);
  ASSERT_EQ(real.size(), index.motions.size());
  const Recognizers recognizers = real.recognizers([](size_t) { return true; });
  auto report = evaluate(*model, data.skeleton, *evaluator, real, recognizers, {.alpha = 0.3f});
  ASSERT_EQ(report.fid.contents.size(), 14u);
  for (const auto& row : report.fid.cells)
    for (double v : row) EXPECT_TRUE(std::isfinite(v) && v >= 0);
  EXPECT_EQ(report.generated.clips[0] + report.generated.clips[1] + report.generated.clips[2] + report.generated.clips[3],
            14u * 44u);
  EXPECT_EQ(report.reconstruction.clips, report.generated.clips);
  // The workload's contents without any emotional take, each with every style motion (44).
  EXPECT_EQ(report.untaught_contents, (std::vector<std::string>{"kick", "punch", "respond", "slash"}));
  EXPECT_EQ(report.untaught.clips[0] + report.untaught.clips[1] + report.untaught.clips[2] + report.untaught.clips[3], 4u * 44u);

  // Real takes against their normal take: the 44 emotional takes of the 10 contents that have them.
  auto contents = contents_with_styled_takes(index, data.styles);
  EXPECT_EQ(contents.size(), 10u);
  const auto takes = real_take_scores(real, *evaluator);
  EXPECT_EQ(takes.size(), 44u);
  const Figures t = summarize(takes, 4);
  EXPECT_GT(mean_of(t.emotion[0]), 0.5);  // chance is 0.2
  EXPECT_GT(mean_of(t.content[1]), 0.3);  // chance is 1/16
  EXPECT_GT(mean_of(t.closeness), 1.0);

  const auto accuracy = real.cross_validate();
  EXPECT_EQ(accuracy.emotion[0].clips, 64u);
  EXPECT_EQ(accuracy.content[1].clips, 174u);
  for (int r = 0; r < kRecognizers; ++r) EXPECT_GT(accuracy.emotion[r].clip_accuracy, 0.4) << recognizer_name(r);

  // Held-out folds cover each content with emotional takes once; their jobs use no withheld take.
  const auto folds = held_out_folds(index, data.styles, 5);
  ASSERT_EQ(folds.size(), 5u);
  std::vector<std::string> covered;
  for (const auto& f : folds) {
    covered.insert(covered.end(), f.contents.begin(), f.contents.end());
    for (const auto& job : held_out_jobs(index, data.styles, f, 0.3f)) {
      EXPECT_FALSE(withheld(real, real.find(job.style), f)) << job.style;
      EXPECT_NE(std::find(f.contents.begin(), f.contents.end(), real.entry(real.find(job.content)).content), f.contents.end());
    }
  }
  std::sort(covered.begin(), covered.end());
  std::sort(contents.begin(), contents.end());
  EXPECT_EQ(covered, contents);

  write_reports(dir, {report, report}, t, accuracy, "svg");
  for (const char* file : {"fid.csv", "fid.md", "fid.svg", "results.csv", "results.md", "recognition.csv", "recognition.md",
                           "report.md"})
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace emovae::eval
