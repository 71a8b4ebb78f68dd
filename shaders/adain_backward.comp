#version 450
#extension GL_GOOGLE_include_directive : require
// Adds the gradients of adain's output into dx (content) and dy (style). One invocation per
// column, sequential sums (see adain.comp).
#include "adain_stats.glsl"
layout(local_size_x_id = 0) in;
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
  uint c = gl_GlobalInvocationID.x;
  if (c >= p.cols) return;
  float mx, sx, my, sy;
  EMOVAE_COLUMN_STATS(x, p.x_off, p.x_ld, p.x_rows, c, p.eps, mx, sx)
  EMOVAE_COLUMN_STATS(y, p.y_off, p.y_ld, p.y_rows, c, p.eps, my, sy)
  float sum_g = 0.0, sum_gn = 0.0;
  for (uint r = 0; r < p.x_rows; ++r) {
    float gv = g[p.g_off + r * p.g_ld + c];
    float n = (x[p.x_off + r * p.x_ld + c] - mx) / sx;
    sum_g += gv;
    sum_gn += gv * n;
  }
  float rows = float(p.x_rows);
  float mean_g = sum_g / rows, mean_gn = sum_gn / rows;
  for (uint r = 0; r < p.x_rows; ++r) {
    float gv = g[p.g_off + r * p.g_ld + c];
    float n = (x[p.x_off + r * p.x_ld + c] - mx) / sx;
    dx[p.dx_off + r * p.dx_ld + c] += (1.0 - p.alpha) * gv + p.alpha * sy / sx * (gv - mean_g - n * mean_gn);
  }
  float d_sigma_y = p.alpha * sum_gn, d_mean_y = p.alpha * sum_g;
  float yrows = float(p.y_rows);
  for (uint r = 0; r < p.y_rows; ++r)
    dy[p.dy_off + r * p.dy_ld + c] += d_mean_y / yrows + d_sigma_y * (y[p.y_off + r * p.y_ld + c] - my) / (yrows * sy);
}
