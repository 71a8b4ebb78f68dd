#version 450
// dst[r, c] = scale (sum of x[r count + i, c] over i < count, in order of i): a mean over each
// clip's time, upsampling's backward. One invocation per element of dst.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) writeonly buffer D { float dst[]; };
layout(push_constant) uniform P { uint x_off, x_ld, d_off, d_ld, cols, count, total; float scale; } p;
void main() {
  for (uint i = gl_GlobalInvocationID.x; i < p.total; i += gl_NumWorkGroups.x * gl_WorkGroupSize.x) {
    const uint r = i / p.cols, c = i % p.cols;
    float sum = 0.0;
    for (uint k = 0; k < p.count; ++k) sum += x[p.x_off + (r * p.count + k) * p.x_ld + c];
    dst[p.d_off + r * p.d_ld + c] = p.scale * sum;
  }
}
