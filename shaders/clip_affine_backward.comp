#version 450
// dx = d_out (1 + scale); d_scale_shift[k] = (sum over clip k's frames of d_out x | of d_out),
// in order of the frames. One invocation per clip and column.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) readonly buffer S { float ss[]; };
layout(binding = 2) readonly buffer G { float g[]; };
layout(binding = 3) writeonly buffer DX { float dx[]; };
layout(binding = 4) writeonly buffer DS { float ds[]; };
layout(push_constant) uniform P {
  uint x_off, x_ld, s_off, s_ld, g_off, g_ld, dx_off, dx_ld, ds_off, ds_ld, cols, frames, total;
} p;
void main() {
  for (uint i = gl_GlobalInvocationID.x; i < p.total; i += gl_NumWorkGroups.x * gl_WorkGroupSize.x) {
    const uint clip = i / p.cols, c = i % p.cols, first = clip * p.frames;
    const float gain = 1.0 + ss[p.s_off + clip * p.s_ld + c];
    float d_scale = 0.0, d_shift = 0.0;
    for (uint t = 0; t < p.frames; ++t) {
      const float gv = g[p.g_off + (first + t) * p.g_ld + c];
      d_scale += gv * x[p.x_off + (first + t) * p.x_ld + c];
      d_shift += gv;
      dx[p.dx_off + (first + t) * p.dx_ld + c] = gv * gain;
    }
    ds[p.ds_off + clip * p.ds_ld + c] = d_scale;
    ds[p.ds_off + clip * p.ds_ld + p.cols + c] = d_shift;
  }
}
