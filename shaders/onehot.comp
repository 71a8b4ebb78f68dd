#version 450
// dst[r, c] = (c == labels[r]): one invocation per row.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer L { float labels[]; };
layout(binding = 1) writeonly buffer D { float dst[]; };
layout(push_constant) uniform P { uint l_off, l_ld, d_off, d_ld, rows, cols; } p;
void main() {
  uint r = gl_GlobalInvocationID.x;
  if (r >= p.rows) return;
  float label = labels[p.l_off + r * p.l_ld];
  for (uint c = 0; c < p.cols; ++c) dst[p.d_off + r * p.d_ld + c] = float(c) == label ? 1.0 : 0.0;
}
