#version 450
// dst[k T + t, c] = x (1 + scale_shift[k, c]) + scale_shift[k, C + c]: AdaIN's modulation of
// clip k by its code. One invocation per element of dst.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) readonly buffer S { float ss[]; };
layout(binding = 2) writeonly buffer D { float dst[]; };
layout(push_constant) uniform P { uint x_off, x_ld, s_off, s_ld, d_off, d_ld, cols, frames, total; } p;
void main() {
  for (uint i = gl_GlobalInvocationID.x; i < p.total; i += gl_NumWorkGroups.x * gl_WorkGroupSize.x) {
    const uint r = i / p.cols, c = i % p.cols, s = p.s_off + (r / p.frames) * p.s_ld + c;
    dst[p.d_off + r * p.d_ld + c] = x[p.x_off + r * p.x_ld + c] * (1.0 + ss[s]) + ss[s + p.cols];
  }
}
