#version 450
#extension GL_GOOGLE_include_directive : require
// Row r of y against row (r mod t_rows) of t, weighted by w[r] (1 where w_ld is 0): the row's
// weighted squared error and the gradient w grad_scale 2 (y - t), times (1 - y^2) for a tanh
// output. Each workgroup takes 4 rows, each row's columns strided over 16 lanes (reduce.glsl):
// few barriers per row (lavapipe runs every barrier as a switch between its 8-lane chunks).
#define REDUCE_LANES 16
#define REDUCE_ROWS 4
#include "reduce.glsl"
layout(binding = 0) readonly buffer Yb { float y[]; };
layout(binding = 1) readonly buffer T { float t[]; };
layout(binding = 2) readonly buffer W { float w[]; };
layout(binding = 3) writeonly buffer D { float dy[]; };
layout(binding = 4) writeonly buffer S { float sq_rows[]; };
layout(push_constant) uniform P {
  uint y_off, y_ld, t_off, t_ld, t_rows, w_off, w_ld, d_off, d_ld, s_off, s_ld, rows, cols;
  float grad_scale;
  uint through_tanh;
} p;
void main() {
  const uint r = gl_WorkGroupID.x * REDUCE_ROWS + gl_LocalInvocationID.y;
  const bool live = r < p.rows;  // the last workgroup's spare rows still take part in the barriers
  const float weight = live && p.w_ld != 0u ? w[p.w_off + r * p.w_ld] : 1.0;
  const uint yrow = p.y_off + r * p.y_ld, trow = p.t_off + (r % p.t_rows) * p.t_ld;
  float own = 0.0;
  for (uint c = gl_LocalInvocationID.x; live && c < p.cols; c += REDUCE_LANES) {
    const float v = y[yrow + c];
    const float diff = v - t[trow + c];
    own += diff * diff;
    float grad = weight * p.grad_scale * 2.0 * diff;
    if (p.through_tanh != 0u) grad *= 1.0 - v * v;
    dy[p.d_off + r * p.d_ld + c] = grad;
  }
  const float sum = reduce_sum(own);
  if (live && gl_LocalInvocationID.x == 0u) sq_rows[p.s_off + r * p.s_ld] = weight * sum;
}
