#version 450
#extension GL_GOOGLE_include_directive : require
// z = mu + exp(logvar / 2) * eps with eps from Philox (philox.glsl), and each row's KL term.
// One invocation per row; stats rows are [mu (L) | logvar (L)].
#include "philox.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer S { float stats[]; };
layout(binding = 1) readonly buffer C { uint control[]; };
layout(binding = 2) writeonly buffer E { float eps[]; };
layout(binding = 3) writeonly buffer Z { float z[]; };
layout(binding = 4) writeonly buffer K { float kl_rows[]; };
layout(push_constant) uniform P {
  uint s_off, s_ld, c_off, e_off, e_ld, z_off, z_ld, k_off, k_ld, rows, latent, stream;
} p;
void main() {
  uint r = gl_GlobalInvocationID.x;
  if (r >= p.rows) return;
  uvec2 seed = uvec2(control[p.c_off + 0], control[p.c_off + 1]);
  uvec2 step = uvec2(control[p.c_off + 2], control[p.c_off + 3]);
  float kl = 0.0;
  for (uint c = 0; c < p.latent; ++c) {
    float mu = stats[p.s_off + r * p.s_ld + c];
    float logvar = stats[p.s_off + r * p.s_ld + p.latent + c];
    float e = normal_draw(seed, step, p.stream, r * p.latent + c);
    eps[p.e_off + r * p.e_ld + c] = e;
    z[p.z_off + r * p.z_ld + c] = mu + exp(0.5 * logvar) * e;
    kl += 1.0 + logvar - mu * mu - exp(logvar);
  }
  kl_rows[p.k_off + r * p.k_ld] = -0.5 * kl;
}
