#version 450
#extension GL_GOOGLE_include_directive : require
// Adds the gradients of adain's output into dx (content) and dy (style). One workgroup per
// column (see adain.comp).
#include "reduce.glsl"
#include "adain_stats.glsl"
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) readonly buffer Y { float y[]; };
layout(binding = 2) readonly buffer G { float g[]; };
layout(binding = 3) buffer DX { float dx[]; };
layout(binding = 4) buffer DY { float dy[]; };
layout(push_constant) uniform P {
  uint x_off, x_ld, x_rows, y_off, y_ld, y_rows, g_off, g_ld, dx_off, dx_ld, dy_off, dy_ld, cols;
  float alpha, eps;
} p;
void main() {
  const uint c = gl_WorkGroupID.x, first = gl_LocalInvocationID.x;
  float mx, sx, my, sy;
  EMOVAE_COLUMN_STATS(x, p.x_off, p.x_ld, p.x_rows, c, p.eps, mx, sx)
  EMOVAE_COLUMN_STATS(y, p.y_off, p.y_ld, p.y_rows, c, p.eps, my, sy)
  float own_g = 0.0, own_gn = 0.0;
  for (uint r = first; r < p.x_rows; r += REDUCE_LANES) own_g += g[p.g_off + r * p.g_ld + c];
  for (uint r = first; r < p.x_rows; r += REDUCE_LANES)
    own_gn += g[p.g_off + r * p.g_ld + c] * ((x[p.x_off + r * p.x_ld + c] - mx) / sx);
  const float sum_g = reduce_sum(own_g);
  const float sum_gn = reduce_sum(own_gn);
  const float rows = float(p.x_rows);
  const float mean_g = sum_g / rows, mean_gn = sum_gn / rows;
  for (uint r = first; r < p.x_rows; r += REDUCE_LANES) {
    const float gv = g[p.g_off + r * p.g_ld + c];
    const float n = (x[p.x_off + r * p.x_ld + c] - mx) / sx;
    dx[p.dx_off + r * p.dx_ld + c] += (1.0 - p.alpha) * gv + p.alpha * sy / sx * (gv - mean_g - n * mean_gn);
  }
  const float d_sigma_y = p.alpha * sum_gn, d_mean_y = p.alpha * sum_g;
  const float yrows = float(p.y_rows);
  for (uint r = first; r < p.y_rows; r += REDUCE_LANES)
    dy[p.dy_off + r * p.dy_ld + c] += d_mean_y / yrows + d_sigma_y * (y[p.y_off + r * p.y_ld + c] - my) / (yrows * sy);
}
