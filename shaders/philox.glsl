// Philox 4x32-10 and standard normal draws: the GLSL twin of host/nn/philox.cpp. Every float
// operation is `precise` (no FMA contraction), so both sides round identically.

uvec4 philox4x32_10(uvec4 c, uvec2 k) {
  for (int round = 0; round < 10; ++round) {
    if (round > 0) k += uvec2(0x9E3779B9u, 0xBB67AE85u);
    uint hi0, lo0, hi1, lo1;
    umulExtended(0xD2511F53u, c.x, hi0, lo0);
    umulExtended(0xCD9E8D57u, c.z, hi1, lo1);
    c = uvec4(hi1 ^ c.y ^ k.x, lo1, hi0 ^ c.w ^ k.y, lo0);
  }
  return c;
}

float philox_log(float x) {
  uint bits = floatBitsToUint(x);
  int e = int((bits >> 23) & 0xFFu) - 126;
  precise float m = uintBitsToFloat((bits & 0x807FFFFFu) | 0x3F000000u);
  if (m < 0.70710678) {
    e -= 1;
    m = m + m - 1.0;
  } else {
    m = m - 1.0;
  }
  precise float z = m * m;
  precise float y = 7.0376836292e-2;
  y = y * m - 1.1514610310e-1;
  y = y * m + 1.1676998740e-1;
  y = y * m - 1.2420140846e-1;
  y = y * m + 1.4249322787e-1;
  y = y * m - 1.6668057665e-1;
  y = y * m + 2.0000714765e-1;
  y = y * m - 2.4999993993e-1;
  y = y * m + 3.3333331174e-1;
  y = y * m * z;
  precise float fe = float(e);
  y = y + -2.12194440e-4 * fe;
  y = y + -0.5 * z;
  precise float r = m + y;
  r = r + 0.693359375 * fe;
  return r;
}

float philox_sqrt(float x) {
  if (x <= 0.0) return 0.0;
  precise float y = uintBitsToFloat(0x5F3759DFu - (floatBitsToUint(x) >> 1));
  precise float h = 0.5 * x;
  for (int i = 0; i < 3; ++i) y = y * (1.5 - h * y * y);
  precise float r = x * y;
  return r;
}

const float kOctantSin[8] = float[8](0.38268343, 0.92387953, 0.92387953, 0.38268343,
                                     -0.38268343, -0.92387953, -0.92387953, -0.38268343);
const float kOctantCos[8] = float[8](0.92387953, 0.38268343, -0.38268343, -0.92387953,
                                     -0.92387953, -0.38268343, 0.38268343, 0.92387953);

void philox_sincos_turns(float turns, out float s, out float c) {
  precise float t = turns * 8.0;
  int octant = min(int(t), 7);
  precise float f = (t - float(octant)) - 0.5;
  precise float d = f * 0.78539816;
  precise float d2 = d * d;
  precise float sd = -1.9841270e-4;
  sd = sd * d2 + 8.3333333e-3;
  sd = sd * d2 - 1.6666667e-1;
  sd = sd * d2 + 1.0;
  sd = sd * d;
  precise float cd = 2.4801587e-5;
  cd = cd * d2 - 1.3888889e-3;
  cd = cd * d2 + 4.1666667e-2;
  cd = cd * d2 - 0.5;
  cd = cd * d2 + 1.0;
  precise float ps = kOctantSin[octant] * cd + kOctantCos[octant] * sd;
  precise float pc = kOctantCos[octant] * cd - kOctantSin[octant] * sd;
  s = ps;
  c = pc;
}

// seed and step as (low, high) 32-bit halves.
float normal_draw(uvec2 seed, uvec2 step, uint stream, uint element) {
  uvec4 block = philox4x32_10(uvec4(element / 4u, step.x, step.y, stream), seed);
  uint pair = (element % 4u) / 2u;
  uint b1 = pair == 0u ? block.x : block.z;
  uint b2 = pair == 0u ? block.y : block.w;
  precise float u1 = (float(b1 >> 8) + 0.5) * 5.9604645e-8;
  precise float u2 = float(b2 >> 8) * 5.9604645e-8;
  precise float radius = philox_sqrt(-2.0 * philox_log(u1));
  float s, c;
  philox_sincos_turns(u2, s, c);
  precise float out_value = (element % 2u == 0u) ? radius * c : radius * s;
  return out_value;
}
