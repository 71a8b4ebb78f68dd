#version 450
// o = a - b, element by element: x over the columns, one workgroup row per row.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer A { float a[]; };
layout(binding = 1) readonly buffer B { float b[]; };
layout(binding = 2) writeonly buffer O { float o[]; };
layout(push_constant) uniform P { uint a_off, a_ld, b_off, b_ld, o_off, o_ld, rows, cols; } p;
void main() {
  const uint c = gl_GlobalInvocationID.x, r = gl_WorkGroupID.y;
  if (c >= p.cols) return;
  o[p.o_off + r * p.o_ld + c] = a[p.a_off + r * p.a_ld + c] - b[p.b_off + r * p.b_ld + c];
}
