#version 450
// Adam with bias correction, in place, four parameters per invocation. Reads are vec4 texel
// fetches and writes vec4 image stores (lavapipe's fast paths; the flat tensors start on a
// multiple of 4 floats). lr and corrections come from the control block the host rewrites
// before each replay.
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer P;
layout(binding = 1) uniform samplerBuffer G;
layout(binding = 2) uniform samplerBuffer M;
layout(binding = 3) uniform samplerBuffer V;
layout(binding = 4, rgba32f) uniform writeonly imageBuffer P_out;
layout(binding = 5, rgba32f) uniform writeonly imageBuffer M_out;
layout(binding = 6, rgba32f) uniform writeonly imageBuffer V_out;
layout(binding = 7) readonly buffer C { uint control[]; };
layout(push_constant) uniform Push { uint p_off, g_off, m_off, v_off, c_off, count; float beta1, beta2, epsilon; } p;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (4 * i >= p.count) return;
  float lr = uintBitsToFloat(control[p.c_off + 4]);
  float correction1 = uintBitsToFloat(control[p.c_off + 5]);
  float correction2 = uintBitsToFloat(control[p.c_off + 6]);
  vec4 g = texelFetch(G, int(p.g_off / 4 + i));
  vec4 m0 = texelFetch(M, int(p.m_off / 4 + i)), v0 = texelFetch(V, int(p.v_off / 4 + i));
  vec4 p0 = texelFetch(P, int(p.p_off / 4 + i));
  vec4 mi = p.beta1 * m0 + (1.0 - p.beta1) * g;
  vec4 vi = p.beta2 * v0 + (1.0 - p.beta2) * g * g;
  // Moments below the smallest normal float become zero (as in the CPU reference): a dead
  // unit's moments would otherwise decay through the slow denormal range.
  const float smallest_normal = 1.17549435e-38;
  mi = mix(mi, vec4(0.0), lessThan(abs(mi), vec4(smallest_normal)));
  vi = mix(vi, vec4(0.0), lessThan(abs(vi), vec4(smallest_normal)));
  vec4 step = lr * (mi / correction1) / (sqrt(vi / correction2) + p.epsilon);
  // The last vec4 may reach past the tensor: leave what lies there untouched.
  bvec4 live = lessThan(uvec4(4 * i) + uvec4(0, 1, 2, 3), uvec4(p.count));
  imageStore(M_out, int(p.m_off / 4 + i), mix(m0, mi, live));
  imageStore(V_out, int(p.v_off / 4 + i), mix(v0, vi, live));
  imageStore(P_out, int(p.p_off / 4 + i), mix(p0, p0 - step, live));
}
