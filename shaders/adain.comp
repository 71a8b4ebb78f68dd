#version 450
#extension GL_GOOGLE_include_directive : require
// out = (1 - alpha) x + alpha (sigma_y (x - mu_x) / sigma_x + mu_y), statistics per column
// over rows. One workgroup per column; rows strided over its invocations.
#include "reduce.glsl"
#include "adain_stats.glsl"
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) readonly buffer Y { float y[]; };
layout(binding = 2) writeonly buffer O { float o[]; };
layout(push_constant) uniform P {
  uint x_off, x_ld, x_rows, y_off, y_ld, y_rows, o_off, o_ld, cols;
  float alpha, eps;
} p;
void main() {
  const uint c = gl_WorkGroupID.x;
  float mx, sx, my, sy;
  EMOVAE_COLUMN_STATS(x, p.x_off, p.x_ld, p.x_rows, c, p.eps, mx, sx)
  EMOVAE_COLUMN_STATS(y, p.y_off, p.y_ld, p.y_rows, c, p.eps, my, sy)
  for (uint r = gl_LocalInvocationID.x; r < p.x_rows; r += REDUCE_LANES) {
    const float v = x[p.x_off + r * p.x_ld + c];
    o[p.o_off + r * p.o_ld + c] = (1.0 - p.alpha) * v + p.alpha * (sy * ((v - mx) / sx) + my);
  }
}
