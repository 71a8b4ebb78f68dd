#version 450
#extension GL_GOOGLE_include_directive : require
// dx = (g - mean(g) - n mean(g n)) / sigma per clip and column, n the normalised x: the gradient
// through instance_norm. One invocation per clip and column.
#include "clip_stats.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) readonly buffer G { float g[]; };
layout(binding = 2) writeonly buffer DX { float dx[]; };
layout(push_constant) uniform P { uint x_off, x_ld, g_off, g_ld, dx_off, dx_ld, cols, frames, total; float eps; } p;
void main() {
  for (uint i = gl_GlobalInvocationID.x; i < p.total; i += gl_NumWorkGroups.x * gl_WorkGroupSize.x) {
    const uint first = (i / p.cols) * p.frames, c = i % p.cols;
    float mean, sigma;
    EMOVAE_CLIP_STATS(x, p.x_off, p.x_ld, first, p.frames, c, p.eps, mean, sigma)
    float sum_g = 0.0, sum_gn = 0.0;
    for (uint t = 0; t < p.frames; ++t) sum_g += g[p.g_off + (first + t) * p.g_ld + c];
    for (uint t = 0; t < p.frames; ++t)
      sum_gn += g[p.g_off + (first + t) * p.g_ld + c] * ((x[p.x_off + (first + t) * p.x_ld + c] - mean) / sigma);
    const float mean_g = sum_g / float(p.frames), mean_gn = sum_gn / float(p.frames);
    for (uint t = 0; t < p.frames; ++t) {
      const float n = (x[p.x_off + (first + t) * p.x_ld + c] - mean) / sigma;
      dx[p.dx_off + (first + t) * p.dx_ld + c] = (g[p.g_off + (first + t) * p.g_ld + c] - mean_g - n * mean_gn) / sigma;
    }
  }
}
