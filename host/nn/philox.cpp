// Compiled with -ffp-contract=off (see CMakeLists.txt): each float operation rounds on its own,
// exactly as the `precise` GLSL twin does.
#include "host/nn/philox.h"

#include <bit>

namespace emovae::nn {

std::array<uint32_t, 4> philox4x32_10(std::array<uint32_t, 4> c, std::array<uint32_t, 2> k) {
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += 0x9E3779B9u;
      k[1] += 0xBB67AE85u;
    }
    uint64_t p0 = uint64_t(0xD2511F53u) * c[0];
    uint64_t p1 = uint64_t(0xCD9E8D57u) * c[2];
    c = {uint32_t(p1 >> 32) ^ c[1] ^ k[0], uint32_t(p1), uint32_t(p0 >> 32) ^ c[3] ^ k[1], uint32_t(p0)};
  }
  return c;
}

// Cephes' logf: frexp by bit manipulation, then a degree-9 polynomial on [sqrt(1/2), sqrt(2)).
float philox_log(float x) {
  uint32_t bits = std::bit_cast<uint32_t>(x);
  int e = int((bits >> 23) & 0xFFu) - 126;
  float m = std::bit_cast<float>((bits & 0x807FFFFFu) | 0x3F000000u);  // [0.5, 1)
  if (m < 0.70710678f) {
    e -= 1;
    m = m + m - 1.0f;
  } else {
    m = m - 1.0f;
  }
  float z = m * m;
  float y = 7.0376836292e-2f;
  y = y * m - 1.1514610310e-1f;
  y = y * m + 1.1676998740e-1f;
  y = y * m - 1.2420140846e-1f;
  y = y * m + 1.4249322787e-1f;
  y = y * m - 1.6668057665e-1f;
  y = y * m + 2.0000714765e-1f;
  y = y * m - 2.4999993993e-1f;
  y = y * m + 3.3333331174e-1f;
  y = y * m * z;
  float fe = float(e);
  y = y + -2.12194440e-4f * fe;
  y = y + -0.5f * z;
  float r = m + y;
  return r + 0.693359375f * fe;
}

// x * rsqrt(x), rsqrt by the classic bit-level guess and three Newton steps.
float philox_sqrt(float x) {
  if (x <= 0.0f) return 0.0f;
  float y = std::bit_cast<float>(0x5F3759DFu - (std::bit_cast<uint32_t>(x) >> 1));
  float h = 0.5f * x;
  for (int i = 0; i < 3; ++i) y = y * (1.5f - h * y * y);
  return x * y;
}

// Octant reduction: 2*pi*turns = c + d with c the centre of one of 8 octants (exact table) and
// |d| <= pi/8, then Taylor polynomials in d.
void philox_sincos_turns(float turns, float& s, float& c) {
  static constexpr float kSin[8] = {0.38268343f, 0.92387953f, 0.92387953f, 0.38268343f,
                                    -0.38268343f, -0.92387953f, -0.92387953f, -0.38268343f};
  static constexpr float kCos[8] = {0.92387953f, 0.38268343f, -0.38268343f, -0.92387953f,
                                    -0.92387953f, -0.38268343f, 0.38268343f, 0.92387953f};
  float t = turns * 8.0f;
  int octant = int(t);
  if (octant > 7) octant = 7;
  float f = (t - float(octant)) - 0.5f;
  float d = f * 0.78539816f;
  float d2 = d * d;
  float sd = -1.9841270e-4f;
  sd = sd * d2 + 8.3333333e-3f;
  sd = sd * d2 - 1.6666667e-1f;
  sd = sd * d2 + 1.0f;
  sd = sd * d;
  float cd = 2.4801587e-5f;
  cd = cd * d2 - 1.3888889e-3f;
  cd = cd * d2 + 4.1666667e-2f;
  cd = cd * d2 - 0.5f;
  cd = cd * d2 + 1.0f;
  s = kSin[octant] * cd + kCos[octant] * sd;
  c = kCos[octant] * cd - kSin[octant] * sd;
}

float normal_draw(uint64_t seed, uint64_t step, uint32_t stream, uint32_t element) {
  auto block = philox4x32_10({element / 4, uint32_t(step), uint32_t(step >> 32), stream},
                             {uint32_t(seed), uint32_t(seed >> 32)});
  uint32_t pair = (element % 4) / 2;
  // u1 in (0, 1) so its log is finite; u2 in [0, 1).
  float u1 = (float(block[2 * pair] >> 8) + 0.5f) * 5.9604645e-8f;
  float u2 = float(block[2 * pair + 1] >> 8) * 5.9604645e-8f;
  float radius = philox_sqrt(-2.0f * philox_log(u1));
  float s, c;
  philox_sincos_turns(u2, s, c);
  return (element % 2 == 0) ? radius * c : radius * s;
}

}  // namespace emovae::nn
