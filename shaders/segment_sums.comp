#version 450
#extension GL_GOOGLE_include_directive : require
// o[k] = scale * (sum of the values of segment k). One workgroup per segment (reduce.glsl).
#include "reduce.glsl"
layout(binding = 0) readonly buffer V { float values[]; };
layout(binding = 1) writeonly buffer O { float o[]; };
layout(push_constant) uniform P { uint v_off, v_ld, o_off, o_ld, segment; float scale; } p;
void main() {
  const uint k = gl_WorkGroupID.x;
  float own = 0.0;
  for (uint i = gl_LocalInvocationID.x; i < p.segment; i += REDUCE_LANES) own += values[p.v_off + (k * p.segment + i) * p.v_ld];
  const float sum = reduce_sum(own);
  if (gl_LocalInvocationID.x == 0u) o[p.o_off + k * p.o_ld] = p.scale * sum;
}
