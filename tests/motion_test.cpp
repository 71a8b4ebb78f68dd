// BVH reading and writing, features, forward kinematics and the data set index, on small files
// the tests write themselves; and, where EMOVAE_DATA points at it, on the real data set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <unistd.h>

#include <glm/geometric.hpp>

#include "host/io/atomic_file.h"
#include "host/motion/bvh.h"
#include "host/motion/dataset.h"
#include "host/motion/features.h"
#include "host/motion/kinematics.h"

namespace emovae::motion {
namespace {
namespace fs = std::filesystem;

// Two roots would be unusual; a chain with an End Site, a joint with 3 channels in another
// order, and a root with 6.
const char* kSmall = R"(HIERARCHY
ROOT hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Yrotation Xrotation Zrotation
    JOINT head
    {
      OFFSET 0 5 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 2 0
      }
    }
  }
  JOINT leg
  {
    OFFSET 3 0 0
    CHANNELS 1 Xrotation
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 10 20 30 -170 179.5 5 1e-3 -2.5e+1 0 90
4 5.5 6 0 0 0 0 0 0 0 0 0 -45
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// The error names the source, the line and what was expected.
void expect_error(const std::string& text, const std::string& line, const std::string& words) {
  try {
    parse_bvh(text, "test.bvh");
    ADD_FAILURE() << "no error for a file expected to fail with " << words;
  } catch (const BvhError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("test.bvh:" + line + ":"), std::string::npos) << what;
    EXPECT_NE(what.find(words), std::string::npos) << what;
  }
}

TEST(BvhTest, ParsesAnyHierarchyAndChannelOrder) {
  Motion m = parse_bvh(kSmall, "small.bvh");
  ASSERT_EQ(m.skeleton.joints.size(), 4u);
  EXPECT_EQ(m.skeleton.channel_count(), 13u);
  EXPECT_EQ(m.skeleton.joints[1].channels, (std::vector<Channel>{Channel::Yrotation, Channel::Xrotation, Channel::Zrotation}));
  EXPECT_EQ(m.skeleton.joints[3].parent, 0);
  EXPECT_TRUE(m.skeleton.joints[2].has_end_site);
  EXPECT_EQ(m.frame_count, 2u);
  EXPECT_DOUBLE_EQ(m.frame(0)[10], -25.0);
  EXPECT_DOUBLE_EQ(m.frame(1)[12], -45.0);
}

TEST(BvhTest, WritingAndReadingBackKeepsEverything) {
  Motion m = parse_bvh(kSmall, "small.bvh");
  Motion back = parse_bvh(format_bvh(m), "written.bvh");
  EXPECT_TRUE(back.skeleton.same_layout(m.skeleton));
  for (size_t i = 0; i < m.skeleton.joints.size(); ++i) {
    EXPECT_EQ(back.skeleton.joints[i].offset, m.skeleton.joints[i].offset);
    EXPECT_EQ(back.skeleton.joints[i].has_end_site, m.skeleton.joints[i].has_end_site);
    EXPECT_EQ(back.skeleton.joints[i].end_site, m.skeleton.joints[i].end_site);
  }
  EXPECT_EQ(back.frame_time, m.frame_time);
  EXPECT_EQ(back.values, m.values);  // shortest round-trip formatting: exact
  std::string text = format_bvh(m);
  EXPECT_NE(text.find("Frames: 2\nFrame Time: 0.0333333\n"), std::string::npos);
}

TEST(BvhTest, NoNonFiniteValueIsWritten) {
  const fs::path dir = fs::temp_directory_path() / ("emovae_nan_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Motion m = parse_bvh(kSmall, "small.bvh");
  const Joint& joint = m.skeleton.joints[1];
  m.frame(1)[joint.first_channel + 2] = std::nan("");
  try {
    write_bvh(m, dir / "nan.bvh");
    ADD_FAILURE() << "a NaN was written";
  } catch (const BvhError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "nan.bvh").string() + ": refusing to write a non-finite value"), std::string::npos) << what;
    EXPECT_NE(what.find("frame 2, " + joint.name + " " + channel_name(joint.channels[2])), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir / "nan.bvh"));
  m.frame(1)[joint.first_channel + 2] = INFINITY;
  EXPECT_THROW(format_bvh(m), BvhError);
  // Tables: a nan or inf field is refused, naming the file and the line; names that merely
  // contain the letters pass.
  io::write_table_atomically(dir / "ok.csv", "content,fid\ninflate,0.5\nnanny,1\n");
  EXPECT_TRUE(fs::exists(dir / "ok.csv"));
  for (const char* bad : {"a,b\nx,nan\n", "| a | b |\n| x | -inf% |\n", "a\n1 (NaN)\n"}) {
    try {
      io::write_table_atomically(dir / "bad.md", bad);
      ADD_FAILURE() << "written: " << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find((dir / "bad.md").string() + ":2: a non-finite value"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "bad.md"));
  }
  fs::remove_all(dir);
}

TEST(BvhTest, AtomicWriteLeavesNoPartialFile) {
  fs::path dir = fs::temp_directory_path() / "emovae_bvh_write";
  fs::create_directories(dir);
  Motion m = parse_bvh(kSmall, "small.bvh");
  write_bvh(m, dir / "out.bvh");
  EXPECT_EQ(read_bvh(dir / "out.bvh").values, m.values);
  EXPECT_THROW(write_bvh(m, dir / "missing-folder" / "out.bvh"), std::runtime_error);
  for (const auto& item : fs::directory_iterator(dir)) EXPECT_EQ(item.path().filename(), "out.bvh");
  fs::remove_all(dir);
}

TEST(BvhTest, BadInputNamesTheLineAndWhatWasExpected) {
  std::string s = kSmall;
  expect_error(s.substr(0, s.find("MOTION")), "26", "expected MOTION");        // truncated, missing MOTION
  expect_error(s.substr(0, s.find("4 5.5")), "30", "expected 2 frames");        // Frames: larger than the lines
  expect_error(replaced(s, "Frames: 2", "Frames: 3"), "31", "expected 3 frames");
  expect_error(replaced(s, " 0 90\n", " 0\n"), "29", "has 12 values, expected 13");
  expect_error(replaced(s, " 0 90\n", " 0 90 1\n"), "29", "has 14 values, expected 13");
  expect_error(replaced(s, "179.5", "1x9"), "29", "value 8 of frame 0 (a number), found '1x9'");
  expect_error(replaced(s, "179.5", "nan"), "29", "must be finite");
  expect_error(replaced(s, "179.5", "inf"), "29", "must be finite");
  expect_error(replaced(s, "OFFSET 3 0 0", "OFFSET 3 zero 0"), "22", "OFFSET y (a number)");
  expect_error(replaced(s, "Xrotation\n  }", "Wrotation\n  }"), "23", "unknown channel 'Wrotation'");
  expect_error(replaced(s, "  }\n}\nMOTION", "}\nMOTION"), "25", "expected JOINT, End Site or '}', found 'MOTION'");
  expect_error(replaced(s, "HIERARCHY", "HIERARCHIE"), "1", "expected 'HIERARCHY'");
  expect_error(replaced(s, "Frame Time: 0.0333333", "Frame Time: -1"), "28", "frame time must be positive");
  expect_error(replaced(s, "CHANNELS 1 Xrotation", "CHANNELS 2 Xrotation Xrotation"), "23", "appears twice");
  expect_error("", "1", "expected 'HIERARCHY', found the end of the file");
}

TEST(FeaturesTest, RoundTripKeepsAnglesAndTheTrajectory) {
  Motion m = parse_bvh(kSmall, "small.bvh");
  FeatureLayout layout = feature_layout(m.skeleton);
  EXPECT_EQ(layout.feature_count(), 20u);  // 10 rotation channels
  EXPECT_EQ(layout.position_columns, (std::vector<size_t>{0, 1, 2}));
  auto features = motion_features(m, layout);
  EXPECT_FLOAT_EQ(features[0], std::cos(10 * std::numbers::pi / 180));  // Zrotation of the root, cos
  EXPECT_FLOAT_EQ(features[1], std::sin(10 * std::numbers::pi / 180));
  Motion back = motion_from_features(features, m.frame_count, m, layout);
  for (size_t i = 0; i < m.values.size(); ++i) {
    double d = std::remainder(back.values[i] - m.values[i], 360.0);
    EXPECT_LT(std::abs(d), 1e-4) << "value " << i << ": " << m.values[i] << " came back as " << back.values[i];
  }
}

TEST(KinematicsTest, HandComputedPoses) {
  const double kTol = 1e-12;
  Motion m = parse_bvh(kSmall, "small.bvh");
  std::vector<double> frame(m.skeleton.channel_count(), 0.0);
  // T-pose: cumulative offsets (the root at its position channels).
  Pose rest = forward_kinematics(m.skeleton, frame.data());
  EXPECT_NEAR(glm::distance(rest.joints[1], glm::dvec3(0, 10, 0)), 0, kTol);
  EXPECT_NEAR(glm::distance(rest.joints[2], glm::dvec3(0, 15, 0)), 0, kTol);
  EXPECT_NEAR(glm::distance(rest.end_sites[2], glm::dvec3(0, 17, 0)), 0, kTol);
  EXPECT_NEAR(glm::distance(rest.joints[3], glm::dvec3(3, 0, 0)), 0, kTol);
  // A single 90 degree rotation of the root about each axis (channels 3, 4, 5 = Z, X, Y).
  frame[3] = 90;  // Z: (0, 10, 0) -> (-10, 0, 0)
  EXPECT_NEAR(glm::distance(forward_kinematics(m.skeleton, frame.data()).joints[1], glm::dvec3(-10, 0, 0)), 0, kTol);
  frame[3] = 0;
  frame[4] = 90;  // X: (0, 10, 0) -> (0, 0, 10)
  EXPECT_NEAR(glm::distance(forward_kinematics(m.skeleton, frame.data()).joints[1], glm::dvec3(0, 0, 10)), 0, kTol);
  frame[4] = 0;
  frame[5] = 90;  // Y: (3, 0, 0) -> (0, 0, -3)
  EXPECT_NEAR(glm::distance(forward_kinematics(m.skeleton, frame.data()).joints[3], glm::dvec3(0, 0, -3)), 0, kTol);
  frame[5] = 0;
  // A chain of two rotations: the root turns 90 about Z, the spine 90 about X (its channel 7).
  // Head offset (0,5,0) -> spine X: (0,0,5) -> root Z: (0,0,5); plus the spine at (-10,0,0).
  frame[3] = 90;
  frame[7] = 90;
  Pose chain = forward_kinematics(m.skeleton, frame.data());
  EXPECT_NEAR(glm::distance(chain.joints[2], glm::dvec3(-10, 0, 5)), 0, kTol);
  // Channel order matters: the root with Z=90 then X=90 (Rz * Rx) moves (0,10,0) to (0,0,10)
  // rotated by Rz: still (0,0,10); with the spine back at 0 the head is at (0,0,15).
  frame[7] = 0;
  frame[4] = 90;
  EXPECT_NEAR(glm::distance(forward_kinematics(m.skeleton, frame.data()).joints[2], glm::dvec3(0, 0, 15)), 0, kTol);
  // Position channels replace the root's offset.
  std::fill(frame.begin(), frame.end(), 0.0);
  frame[0] = 1;
  frame[1] = 2;
  frame[2] = 3;
  EXPECT_NEAR(glm::distance(forward_kinematics(m.skeleton, frame.data()).joints[0], glm::dvec3(1, 2, 3)), 0, kTol);
}

// A data set folder of our own: cfg/ and data/ with the given files.
class FakeDataset {
 public:
  FakeDataset() : root_(fs::temp_directory_path() / ("emovae_fake_dataset_" + std::to_string(::getpid()))) {
    fs::remove_all(root_);
    fs::create_directories(root_ / "cfg");
    fs::create_directories(root_ / "data");
    write("cfg/content_label.txt", "dataset-1_walk\ndataset-1_walk-back\n");
    write("cfg/style_label.txt", "dataset-1_normal\ndataset-1_not-confident\n");
  }
  ~FakeDataset() { fs::remove_all(root_); }
  void write(const std::string& name, const std::string& text) { std::ofstream(root_ / name) << text; }
  void motion(const std::string& stem, const std::string& json) {
    write("data/" + stem + ".bvh", kSmall);
    write("data/" + stem + ".json", json);
  }
  const fs::path& root() const { return root_; }

 private:
  fs::path root_;
};

TEST(DatasetTest, IndexesNamesWithHyphensAndSelects) {
  FakeDataset d;
  d.motion("dataset-1_walk-back_not-confident_001", R"({"content": 1, "style": 1})");
  d.motion("dataset-1_walk_normal_002", R"({"content": 0, "style": 0})");
  d.write("data/dataset-1_walk_normal_009.json", R"({"content": 0, "style": 0})");
  DatasetIndex index = scan_dataset(d.root());
  ASSERT_EQ(index.motions.size(), 2u);
  EXPECT_EQ(index.motions[0].content, "walk-back");
  EXPECT_EQ(index.motions[0].style, "not-confident");
  EXPECT_EQ(index.select({"normal"}).size(), 1u);
  EXPECT_EQ(index.select({}, {"walk-back"}).size(), 1u);
  ASSERT_EQ(index.notes.size(), 1u);
  EXPECT_EQ(load_motions(index.motions).size(), 2u);
}

TEST(DatasetTest, LabelsOfAnyPrefixAndTheirErrors) {
  FakeDataset d;
  d.write("cfg/content_label.txt", "dataset-2_walk\ndataset-2_walk-turn-left\n");
  d.write("cfg/style_label.txt", "dataset-2_normal\ndataset-2_active\n");
  d.motion("dataset-2_walk-turn-left_active_001", R"({"content": 1, "style": 1})");
  d.motion("dataset-1_walk_normal_001", R"({"content": 0, "style": 0})");  // another data set's name
  try {
    scan_dataset(d.root());
    FAIL() << "no error";
  } catch (const DatasetError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("1 bad file(s)"), std::string::npos) << what;
    EXPECT_NE(what.find("dataset-1_walk_normal_001.bvh: the name does not follow dataset-2_{content}_{style}_{id}.bvh"),
              std::string::npos) << what;
  }
  fs::remove(d.root() / "data" / "dataset-1_walk_normal_001.bvh");
  fs::remove(d.root() / "data" / "dataset-1_walk_normal_001.json");
  const DatasetIndex index = scan_dataset(d.root());
  EXPECT_EQ(index.prefix, "dataset-2_");
  EXPECT_EQ(index.contents, (std::vector<std::string>{"walk", "walk-turn-left"}));
  ASSERT_EQ(index.motions.size(), 1u);
  EXPECT_EQ(index.motions[0].content, "walk-turn-left");
  EXPECT_EQ(index.motions[0].style, "active");
  // A label of another prefix, or without one, is named by its line.
  for (const auto& [labels, words] : {std::pair{"dataset-2_normal\ndataset-3_active\n", ":2: expected a label 'dataset-2_NAME'"},
                                      {"dataset-2_normal\nactive\n", ":2: expected a label PREFIX_NAME"}}) {
    d.write("cfg/style_label.txt", labels);
    try {
      scan_dataset(d.root());
      ADD_FAILURE() << "no error for " << labels;
    } catch (const DatasetError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("style_label.txt") + words), std::string::npos) << e.what();
    }
  }
}

// The styles a model is conditioned on: the paper's four where the data set has them, else all
// but the neutral one; a choice of the user's is checked against cfg/style_label.txt by name.
TEST(DatasetTest, ChoosesTheStylesAModelIsConditionedOn) {
  FakeDataset d;
  d.write("cfg/content_label.txt", "dataset-2_walk\n");
  d.write("cfg/style_label.txt", "dataset-2_active\ndataset-2_normal\ndataset-2_elderly\n");
  d.motion("dataset-2_walk_active_001", R"({"content": 0, "style": 0})");
  const DatasetIndex bn2 = scan_dataset(d.root());
  EXPECT_EQ(choose_styles(bn2), (data::StyleNames{"normal", "active", "elderly"}));
  EXPECT_EQ(choose_styles(bn2, {"elderly"}), (data::StyleNames{"normal", "elderly"}));
  EXPECT_EQ(choose_styles(bn2, {}, "active"), (data::StyleNames{"active", "normal", "elderly"}));
  auto refused = [&](const std::vector<std::string>& styles, const std::string& neutral, const std::string& words) {
    try {
      choose_styles(bn2, styles, neutral);
      ADD_FAILURE() << "no error, expected " << words;
    } catch (const DatasetError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused({"elderly", "sad"}, "normal", "style 'sad' is not a style of the data set at " + d.root().string() +
                                            " (cfg/style_label.txt: active, normal, elderly)");
  refused({}, "calm", "the neutral style 'calm' is not a style of the data set");
  refused({"elderly", "elderly"}, "normal", "style 'elderly' is named twice");
  refused({"normal"}, "normal", "style 'normal' is the neutral style");

  d.write("cfg/style_label.txt", "dataset-2_normal\ndataset-2_angry\ndataset-2_happy\ndataset-2_sad\ndataset-2_tired\n"
                                 "dataset-2_proud\n");
  d.write("data/dataset-2_walk_active_001.json", R"({"content": 0, "style": 1})");
  fs::rename(d.root() / "data" / "dataset-2_walk_active_001.bvh", d.root() / "data" / "dataset-2_walk_angry_001.bvh");
  fs::rename(d.root() / "data" / "dataset-2_walk_active_001.json", d.root() / "data" / "dataset-2_walk_angry_001.json");
  const DatasetIndex with_emotions = scan_dataset(d.root());
  EXPECT_EQ(choose_styles(with_emotions), data::paper_styles());  // proud is left out: the paper's split
  EXPECT_EQ(choose_styles(with_emotions, {"proud", "sad"}), (data::StyleNames{"normal", "proud", "sad"}));
}

TEST(DatasetTest, EveryBadFileIsNamed) {
  FakeDataset d;
  d.motion("dataset-1_walk_normal_001", R"({"content": 1, "style": 0})");      // JSON disagrees
  d.motion("dataset-1_walk_normal", R"({"content": 0, "style": 0})");          // name off the scheme
  d.motion("dataset-1_run_normal_001", R"({"content": 0, "style": 0})");       // unknown content
  d.motion("dataset-1_walk_normal_003", R"({"content": "walk", "style": 0})");  // field type
  d.motion("dataset-1_walk_normal_004", R"({"content": 0, "style": 7})");      // out of range
  d.write("data/dataset-1_walk_normal_005.bvh", kSmall);                        // no JSON
  try {
    scan_dataset(d.root());
    FAIL() << "no error";
  } catch (const DatasetError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("6 bad file(s)"), std::string::npos) << what;
    EXPECT_NE(what.find("walk_normal_001.json: says content 'walk-back'"), std::string::npos) << what;
    EXPECT_NE(what.find("dataset-1_walk_normal.bvh: the name does not follow"), std::string::npos) << what;
    EXPECT_NE(what.find("content 'run' is not in cfg/content_label.txt"), std::string::npos) << what;
    EXPECT_NE(what.find("walk_normal_003.json: field 'content': expected an integer"), std::string::npos) << what;
    EXPECT_NE(what.find("walk_normal_004.json: field 'style' is 7"), std::string::npos) << what;
    EXPECT_NE(what.find("walk_normal_005.json: missing"), std::string::npos) << what;
  }
}

TEST(DatasetTest, BadMotionFilesAreAllNamedWhenLoading) {
  FakeDataset d;
  d.motion("dataset-1_walk_normal_001", R"({"content": 0, "style": 0})");
  d.motion("dataset-1_walk_normal_002", R"({"content": 0, "style": 0})");
  d.write("data/dataset-1_walk_normal_001.bvh", "HIERARCHY\nROOT a\n{\n");
  d.write("data/dataset-1_walk_normal_002.bvh", replaced(kSmall, "179.5", "x"));
  try {
    load_motions(scan_dataset(d.root()).motions);
    FAIL() << "no error";
  } catch (const DatasetError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("2 motion file(s)"), std::string::npos) << what;
    EXPECT_NE(what.find("walk_normal_001.bvh:4:"), std::string::npos) << what;
    EXPECT_NE(what.find("walk_normal_002.bvh:29:"), std::string::npos) << what;
  }
}

// One pass names every problem: a bad JSON and fifteen broken BVH files, whatever is wrong with
// each, each named with its file (and line); the good motions stay in the index.
TEST(DatasetTest, CheckingAFolderNamesIndexAndMotionProblemsTogether) {
  FakeDataset d;
  d.motion("dataset-1_walk_normal_001", R"({"content": 0, "style": 0})");  // good
  d.motion("dataset-1_walk_normal_002", R"({"content": 0, "style": )");   // JSON cut short
  for (int i = 0; i < 15; ++i) {
    const std::string stem = "dataset-1_walk_normal_" + std::to_string(100 + i);
    d.motion(stem, R"({"content": 0, "style": 0})");
    d.write("data/" + stem + ".bvh", i % 3 == 0 ? "HIERARCHY\nROOT a\n{\n" : i % 3 == 1 ? replaced(kSmall, "179.5", "x") : "");
  }
  const DatasetCheck check = check_dataset(d.root());
  ASSERT_EQ(check.problems.size(), 16u);
  ASSERT_EQ(check.index.motions.size(), 1u);
  EXPECT_EQ(check.motions.size(), 1u);
  size_t json = 0, bvh = 0;
  for (const auto& p : check.problems) {
    json += p.find("walk_normal_002.json: not valid JSON") != std::string::npos;
    for (int i = 0; i < 15; ++i) bvh += p.find("walk_normal_" + std::to_string(100 + i) + ".bvh") != std::string::npos;
  }
  EXPECT_EQ(json, 1u);
  EXPECT_EQ(bvh, 15u);
}

TEST(DatasetTest, AnEmptyOrMissingFolderIsAClearError) {
  FakeDataset d;
  EXPECT_THROW(scan_dataset(d.root()), DatasetError);  // data/ holds no .bvh
  EXPECT_THROW(scan_dataset(d.root() / "nowhere"), DatasetError);
}

// The real data set, where EMOVAE_DATA points at it (CI always sets it).
class RealDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* env = std::getenv("EMOVAE_DATA");
    if (!env || !fs::is_directory(fs::path(env) / "data"))
      GTEST_SKIP() << "EMOVAE_DATA does not point at Bandai-Namco-Research-Motiondataset-1: skipped";
    root_ = env;
  }
  fs::path root_;
};

TEST_F(RealDataset, CountsMatchThePaperNotesAndEveryFileRoundTrips) {
  DatasetIndex index = scan_dataset(root_);
  auto motions = load_motions(index.motions);
  ASSERT_EQ(motions.size(), 174u);
  size_t frames = 0;
  std::map<std::string, std::pair<size_t, size_t>> by_style;
  for (size_t i = 0; i < motions.size(); ++i) {
    frames += motions[i].frame_count;
    by_style[index.motions[i].style].first += 1;
    by_style[index.motions[i].style].second += motions[i].frame_count;
    ASSERT_EQ(motions[i].skeleton.joints.size(), 22u) << index.motions[i].name();
    ASSERT_EQ(feature_layout(motions[i].skeleton).feature_count(), 132u);
    Motion back = parse_bvh(format_bvh(motions[i]), "round trip of " + index.motions[i].name());
    ASSERT_TRUE(back.skeleton.same_layout(motions[i].skeleton));
    ASSERT_EQ(back.values, motions[i].values) << index.motions[i].name();
    EXPECT_NEAR(back.frame_time, 1.0 / 30.0, 1e-6);
  }
  EXPECT_EQ(frames, 31914u);
  EXPECT_EQ(by_style["normal"], std::make_pair(size_t(20), size_t(5112)));
  EXPECT_EQ(by_style["angry"], std::make_pair(size_t(11), size_t(1460)));
  EXPECT_EQ(by_style["happy"], std::make_pair(size_t(11), size_t(1807)));
  EXPECT_EQ(by_style["sad"], std::make_pair(size_t(11), size_t(2866)));
  EXPECT_EQ(by_style["tired"], std::make_pair(size_t(11), size_t(1948)));
}

TEST_F(RealDataset, FeatureRoundTripOfEveryFrameWithin1e4Degrees) {
  DatasetIndex index = scan_dataset(root_);
  auto motions = load_motions(index.motions);
  double worst = 0;
  for (const Motion& m : motions) {
    FeatureLayout layout = feature_layout(m.skeleton);
    Motion back = motion_from_features(motion_features(m, layout), m.frame_count, m, layout);
    for (size_t i = 0; i < m.values.size(); ++i) worst = std::max(worst, std::abs(std::remainder(back.values[i] - m.values[i], 360.0)));
  }
  // float32 cos/sin carry ~6e-8 relative error: atan2 recovers the angle to ~6e-8 rad = 3.4e-6 degrees.
  EXPECT_LT(worst, 1e-4);
}

}  // namespace
}  // namespace emovae::motion
