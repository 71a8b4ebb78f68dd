// Philox 4x32-10 against Random123's published known-answer vectors; the normal draws'
// building blocks against the C library; the draws' distribution; and bit-identical epsilons
// on the CPU and the Vulkan backend.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>

#include "host/nn/philox.h"
#include "support/backends.h"

namespace emovae {
namespace {

TEST(PhiloxTest, KnownAnswerVectors) {
  using A4 = std::array<uint32_t, 4>;
  EXPECT_EQ(nn::philox4x32_10({0, 0, 0, 0}, {0, 0}), (A4{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(nn::philox4x32_10({0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}, {0xffffffff, 0xffffffff}),
            (A4{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(nn::philox4x32_10({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0}),
            (A4{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

TEST(PhiloxTest, TranscendentalsAreAccurate) {
  // Over the inputs the draws use: log on (0, 1), sqrt on (0, 35], sin/cos of a turn in [0, 1).
  for (int i = 1; i < 200000; ++i) {
    float u = (float(i) + 0.5f) / 200000.0f;
    EXPECT_NEAR(nn::philox_log(u), std::log(double(u)), 4e-7 * std::max(1.0, std::abs(std::log(double(u))))) << u;
    float x = 35.0f * u;
    EXPECT_NEAR(nn::philox_sqrt(x), std::sqrt(double(x)), 3e-7 * std::sqrt(double(x))) << x;
    float s, c;
    nn::philox_sincos_turns(u, s, c);
    EXPECT_NEAR(s, std::sin(2 * M_PI * u), 4e-7) << u;
    EXPECT_NEAR(c, std::cos(2 * M_PI * u), 4e-7) << u;
  }
}

TEST(PhiloxTest, DrawsAreStandardNormal) {
  const int n = 1 << 20;
  double sum = 0, sq = 0, fourth = 0, below = 0;
  for (int i = 0; i < n; ++i) {
    double v = nn::normal_draw(1234, 5, 0, i);
    sum += v;
    sq += v * v;
    fourth += v * v * v * v;
    below += v < -1.0;
  }
  // Standard errors: mean 1/sqrt(n) ~ 0.001, variance sqrt(2/n) ~ 0.0014, fourth moment
  // sqrt(96/n) ~ 0.01, P(v < -1) = 0.158655 with sqrt(p(1-p)/n) ~ 0.00036; 5 standard errors.
  EXPECT_NEAR(sum / n, 0.0, 0.005);
  EXPECT_NEAR(sq / n, 1.0, 0.007);
  EXPECT_NEAR(fourth / n, 3.0, 0.05);
  EXPECT_NEAR(below / n, 0.158655, 0.0018);
}

TEST(PhiloxTest, DrawsDependOnSeedStepStreamAndElement) {
  float base = nn::normal_draw(1, 2, 3, 4);
  EXPECT_NE(base, nn::normal_draw(2, 2, 3, 4));
  EXPECT_NE(base, nn::normal_draw(1, 3, 3, 4));
  EXPECT_NE(base, nn::normal_draw(1, 2, 4, 4));
  EXPECT_NE(base, nn::normal_draw(1, 2, 3, 5));
  EXPECT_NE(nn::normal_draw(1, uint64_t(1) << 32, 0, 0), nn::normal_draw(1, 0, 0, 0));
}

TEST(PhiloxTest, VulkanDrawsTheSameBitsAsTheCpu) {
  const uint32_t rows = 65536 / 4;
  std::vector<float> results[2];
  nn::Backend* backends[2] = {&testing::cpu(), &testing::vulkan()};
  for (int k = 0; k < 2; ++k) {
    nn::Backend& b = *backends[k];
    nn::Tensor stats = b.alloc(rows, 8), control = b.alloc(1, nn::kControlFloats);
    nn::Tensor eps = b.alloc(rows, 4), z = b.alloc(rows, 4), kl = b.alloc(rows, 1);
    b.write_control(control, {0x123456789abcdefull, (uint64_t(7) << 32) + 3, 0, 1, 1});
    b.begin_plan();
    b.reparameterize(stats, control, 2, eps, z, kl);
    b.run(b.end_plan());
    results[k] = b.read(eps);
  }
  int mismatches = 0;
  for (size_t i = 0; i < results[0].size(); ++i)
    if (std::bit_cast<uint32_t>(results[0][i]) != std::bit_cast<uint32_t>(results[1][i]) && mismatches++ < 5)
      ADD_FAILURE() << "epsilon " << i << ": cpu " << results[0][i] << ", vulkan " << results[1][i];
  EXPECT_EQ(mismatches, 0);
  for (size_t i = 0; i < 16; ++i)
    EXPECT_EQ(results[0][i], nn::normal_draw(0x123456789abcdefull, (uint64_t(7) << 32) + 3, 2, uint32_t(i)));
  testing::expect_no_validation_messages();
}

}  // namespace
}  // namespace emovae
