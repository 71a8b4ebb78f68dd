#version 450
// Adam with bias correction, in place, four parameters per invocation (vec4 loads and stores;
// the flat tensors start on a multiple of 4 floats). lr and corrections come from the control
// block the host rewrites before each replay.
layout(local_size_x_id = 0) in;
layout(binding = 0) buffer Pb { vec4 params[]; };
layout(binding = 1) readonly buffer Gb { vec4 grads[]; };
layout(binding = 2) buffer Mb { vec4 m[]; };
layout(binding = 3) buffer Vb { vec4 v[]; };
layout(binding = 4) readonly buffer C { uint control[]; };
layout(push_constant) uniform P { uint p_off, g_off, m_off, v_off, c_off, count; float beta1, beta2, epsilon; } p;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (4 * i >= p.count) return;
  float lr = uintBitsToFloat(control[p.c_off + 4]);
  float correction1 = uintBitsToFloat(control[p.c_off + 5]);
  float correction2 = uintBitsToFloat(control[p.c_off + 6]);
  vec4 g = grads[p.g_off / 4 + i];
  vec4 mi = p.beta1 * m[p.m_off / 4 + i] + (1.0 - p.beta1) * g;
  vec4 vi = p.beta2 * v[p.v_off / 4 + i] + (1.0 - p.beta2) * g * g;
  vec4 step = lr * (mi / correction1) / (sqrt(vi / correction2) + p.epsilon);
  // The last vec4 may reach past the tensor: leave what lies there untouched.
  bvec4 live = lessThan(uvec4(4 * i) + uvec4(0, 1, 2, 3), uvec4(p.count));
  m[p.m_off / 4 + i] = mix(m[p.m_off / 4 + i], mi, live);
  v[p.v_off / 4 + i] = mix(v[p.v_off / 4 + i], vi, live);
  params[p.p_off / 4 + i] = mix(params[p.p_off / 4 + i], params[p.p_off / 4 + i] - step, live);
}
