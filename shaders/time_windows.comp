#version 450
// dst[k S + o, j C + c] = x[k T + o stride + j - padding, c], 0 outside clip k: the windows that
// a 1-D convolution over time multiplies by its weights (host/nn/backend.h). One invocation per
// element of dst in a grid-stride loop, so that any row count fits the dispatch limits.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) writeonly buffer D { float dst[]; };
layout(push_constant) uniform P {
  uint x_off, x_ld, d_off, d_ld, cols, frames, steps, size, stride, padding, total;
} p;
void main() {
  const uint width = p.size * p.cols;
  for (uint i = gl_GlobalInvocationID.x; i < p.total; i += gl_NumWorkGroups.x * gl_WorkGroupSize.x) {
    const uint r = i / width, e = i % width, j = e / p.cols, c = e % p.cols;
    const uint clip = r / p.steps, step = r % p.steps;
    const int t = int(step * p.stride + j) - int(p.padding);
    dst[p.d_off + r * p.d_ld + e] =
        t >= 0 && t < int(p.frames) ? x[p.x_off + (clip * p.frames + uint(t)) * p.x_ld + c] : 0.0;
  }
}
