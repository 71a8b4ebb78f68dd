#version 450
// dst[r, w * F + c] = table[clamp(p + w - (window - 1) / 2, first, last), c], where index row r
// holds (p, first, last) as uint32 bits: the rows of the data set (or of the clips being
// generated) that a step or chunk needs, gathered on the device from a table uploaded once.
// The table is read through texel fetches (it may be larger than a storage binding can be).
// With QUADS (F, and dst's offset and row length, multiples of 4) each invocation copies one
// vec4, written as an image store; otherwise one element, through the storage binding.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool QUADS = false;
layout(binding = 0) uniform samplerBuffer table;
layout(binding = 1) readonly buffer I { uint index[]; };
layout(binding = 2) writeonly buffer D { float dst[]; };
layout(binding = 3, rgba32f) uniform writeonly imageBuffer dst_quads;
layout(push_constant) uniform P { uint t_off, t_ld, t_cols, i_off, i_ld, d_off, dq_off, d_ld, cols, window; } p;
void main() {
  const uint r = gl_WorkGroupID.y;
  const uint e = gl_GlobalInvocationID.x * (QUADS ? 4u : 1u);  // first element of dst's row
  if (e >= p.cols) return;
  const uint w = e / p.t_cols, c = e - w * p.t_cols;
  const uint at = p.i_off + r * p.i_ld;
  const int centre = int(index[at]), first = int(index[at + 1]), last = int(index[at + 2]);
  const uint row = uint(clamp(centre + int(w) - int(p.window - 1u) / 2, first, last));
  const uint element = p.t_off + row * p.t_ld + c;
  if (QUADS)
    imageStore(dst_quads, int((p.dq_off + r * p.d_ld + e) >> 2), texelFetch(table, int(element >> 2)));
  else
    dst[p.d_off + r * p.d_ld + e] = texelFetch(table, int(element >> 2))[element & 3u];
}
