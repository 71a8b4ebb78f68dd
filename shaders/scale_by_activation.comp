#version 450
// dst = x where the activation's output > 0, else slope x: the activation's derivative applied
// element by element. One invocation per element, in a grid-stride loop.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) readonly buffer A { float a[]; };
layout(binding = 2) writeonly buffer D { float dst[]; };
layout(push_constant) uniform P { uint x_off, x_ld, a_off, a_ld, d_off, d_ld, cols, total; float slope; } p;
void main() {
  for (uint i = gl_GlobalInvocationID.x; i < p.total; i += gl_NumWorkGroups.x * gl_WorkGroupSize.x) {
    const uint r = i / p.cols, c = i % p.cols;
    const float v = x[p.x_off + r * p.x_ld + c];
    dst[p.d_off + r * p.d_ld + c] = a[p.a_off + r * p.a_ld + c] > 0.0 ? v : p.slope * v;
  }
}
