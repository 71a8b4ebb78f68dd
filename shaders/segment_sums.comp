#version 450
// out[k] = scale * (sum of values over segment k), summed in order. One invocation per segment.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer V { float values[]; };
layout(binding = 1) writeonly buffer O { float o[]; };
layout(push_constant) uniform P { uint v_off, v_ld, o_off, o_ld, segments, segment; float scale; } p;
void main() {
  uint k = gl_GlobalInvocationID.x;
  if (k >= p.segments) return;
  float sum = 0.0;
  for (uint i = 0; i < p.segment; ++i) sum += values[p.v_off + (k * p.segment + i) * p.v_ld];
  o[p.o_off + k * p.o_ld] = p.scale * sum;
}
