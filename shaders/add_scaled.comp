#version 450
// o = a + scale * b, element by element: x over the columns, one workgroup row per row. The
// product is rounded before the sum (precise: no fused multiply-add), as on the CPU. o may be a.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer A { float a[]; };
layout(binding = 1) readonly buffer B { float b[]; };
layout(binding = 2) writeonly buffer O { float o[]; };
layout(push_constant) uniform P { uint a_off, a_ld, b_off, b_ld, o_off, o_ld, rows, cols, scale_bits; } p;
void main() {
  const uint c = gl_GlobalInvocationID.x, r = gl_WorkGroupID.y;
  if (c >= p.cols) return;
  precise float product = uintBitsToFloat(p.scale_bits) * b[p.b_off + r * p.b_ld + c];
  o[p.o_off + r * p.o_ld + c] = a[p.a_off + r * p.a_ld + c] + product;
}
