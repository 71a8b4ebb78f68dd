// A seeded random mutator over BVH text (the tests' own file, and the data set's smallest file
// where EMOVAE_DATA is set), bounded in iterations: every mutant either parses or is refused
// with a BvhError. This binary is built with AddressSanitizer and UBSan, so a memory error or
// undefined behaviour fails it too.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "host/motion/bvh.h"

namespace emovae::motion {
namespace {

const char* kSeed = "HIERARCHY\nROOT a\n{\n  OFFSET 0 1 2\n  CHANNELS 6 Xposition Yposition Zposition Zrotation "
                    "Xrotation Yrotation\n  JOINT b\n  {\n    OFFSET 1 0 0\n    CHANNELS 3 Zrotation Xrotation "
                    "Yrotation\n    End Site\n    {\n      OFFSET 0 1 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame "
                    "Time: 0.0333333\n0 1 2 3 4 5 6 7 8\n-1 -2 -3 1e5 2.5 -0 1 1 1\n";

std::string mutate(std::string text, std::mt19937& rng) {
  static const std::string pieces[] = {"{", "}", " ", "\n", "nan", "inf", "-", "1e999", "JOINT", "End Site", "ROOT",
                                       "CHANNELS 6", "Frames: 99999999999", "OFFSET", "MOTION", "0.5", "\t", "99"};
  int edits = 1 + rng() % 4;
  for (int e = 0; e < edits && !text.empty(); ++e) {
    size_t at = rng() % text.size();
    switch (rng() % 5) {
      case 0: text[at] = static_cast<char>(rng() % 256); break;
      case 1: text.erase(at, 1 + rng() % 8); break;
      case 2: text.insert(at, pieces[rng() % std::size(pieces)]); break;
      case 3: text.resize(at); break;
      default: text.insert(at, text.substr(rng() % text.size(), rng() % 32)); break;
    }
  }
  return text;
}

void fuzz(const std::string& seed, int iterations, uint32_t rng_seed) {
  std::mt19937 rng(rng_seed);
  int parsed = 0, refused = 0;
  for (int i = 0; i < iterations; ++i) {
    std::string mutant = mutate(seed, rng);
    try {
      Motion m = parse_bvh(mutant, "mutant");
      ASSERT_EQ(m.values.size(), m.frame_count * m.skeleton.channel_count());
      (void)format_bvh(m);
      ++parsed;
    } catch (const BvhError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
  std::printf("%d mutants: %d parsed, %d refused with an error\n", iterations, parsed, refused);
}

TEST(BvhFuzzTest, MutantsOfASmallFileParseOrAreRefused) { fuzz(kSeed, 20000, 1); }

TEST(BvhFuzzTest, MutantsOfARealFileParseOrAreRefused) {
  const char* env = std::getenv("EMOVAE_DATA");
  if (!env) GTEST_SKIP() << "EMOVAE_DATA is not set: skipped";
  std::ifstream in(std::string(env) + "/data/dataset-1_respond_normal_001.bvh");
  if (!in) GTEST_SKIP() << "dataset-1_respond_normal_001.bvh not found under EMOVAE_DATA: skipped";
  std::stringstream text;
  text << in.rdbuf();
  fuzz(text.str(), 300, 2);
}

}  // namespace
}  // namespace emovae::motion
