#version 450
#extension GL_GOOGLE_include_directive : require
// Instance normalisation: dst = (x - mean) / sigma per clip and column, over the clip's frames.
// One invocation per clip and column (the frames of a training clip are few; a long clip's
// columns still give a wide dispatch).
#include "clip_stats.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) writeonly buffer D { float dst[]; };
layout(push_constant) uniform P { uint x_off, x_ld, d_off, d_ld, cols, frames, total; float eps; } p;
void main() {
  for (uint i = gl_GlobalInvocationID.x; i < p.total; i += gl_NumWorkGroups.x * gl_WorkGroupSize.x) {
    const uint first = (i / p.cols) * p.frames, c = i % p.cols;
    float mean, sigma;
    EMOVAE_CLIP_STATS(x, p.x_off, p.x_ld, first, p.frames, c, p.eps, mean, sigma)
    for (uint t = 0; t < p.frames; ++t)
      dst[p.d_off + (first + t) * p.d_ld + c] = (x[p.x_off + (first + t) * p.x_ld + c] - mean) / sigma;
  }
}
