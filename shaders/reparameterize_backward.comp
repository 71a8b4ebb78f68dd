#version 450
// Gradient into [mu | logvar] from dz (through z = mu + exp(logvar/2) eps) plus kl_scale times
// the gradient of the rows' KL terms. One invocation per row.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer S { float stats[]; };
layout(binding = 1) readonly buffer E { float eps[]; };
layout(binding = 2) readonly buffer DZ { float dz[]; };
layout(binding = 3) writeonly buffer DS { float dstats[]; };
layout(push_constant) uniform P {
  uint s_off, s_ld, e_off, e_ld, dz_off, dz_ld, d_off, d_ld, rows, latent;
  float kl_scale;
} p;
void main() {
  uint r = gl_GlobalInvocationID.x;
  if (r >= p.rows) return;
  for (uint c = 0; c < p.latent; ++c) {
    float mu = stats[p.s_off + r * p.s_ld + c];
    float logvar = stats[p.s_off + r * p.s_ld + p.latent + c];
    float g = dz[p.dz_off + r * p.dz_ld + c];
    float e = eps[p.e_off + r * p.e_ld + c];
    dstats[p.d_off + r * p.d_ld + c] = g + p.kl_scale * mu;
    dstats[p.d_off + r * p.d_ld + p.latent + c] = g * 0.5 * exp(0.5 * logvar) * e + p.kl_scale * 0.5 * (exp(logvar) - 1.0);
  }
}
