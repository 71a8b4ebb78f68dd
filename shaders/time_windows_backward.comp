#version 450
// dx[k T + t, c] = the sum of the entries of d_windows that time_windows copied from x[k T + t, c]
// (window j of step o where o stride + j - padding = t), in order of j: a gather over the
// windows that hold each frame, without atomics. One invocation per element of dx.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer G { float g[]; };
layout(binding = 1) writeonly buffer DX { float dx[]; };
layout(push_constant) uniform P {
  uint g_off, g_ld, dx_off, dx_ld, cols, frames, steps, size, stride, padding, total;
} p;
void main() {
  for (uint i = gl_GlobalInvocationID.x; i < p.total; i += gl_NumWorkGroups.x * gl_WorkGroupSize.x) {
    const uint r = i / p.cols, c = i % p.cols, clip = r / p.frames, t = r % p.frames;
    float sum = 0.0;
    for (uint j = 0; j < p.size; ++j) {
      const int reach = int(t + p.padding) - int(j);  // step * stride for the step whose window j holds t
      if (reach < 0 || uint(reach) % p.stride != 0 || uint(reach) / p.stride >= p.steps) continue;
      sum += g[p.g_off + (clip * p.steps + uint(reach) / p.stride) * p.g_ld + j * p.cols + c];
    }
    dx[p.dx_off + r * p.dx_ld + c] = sum;
  }
}
