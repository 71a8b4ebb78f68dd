#version 450
// Forward: dst[k T + t] = scale (x[k T + t] - x[k T + t - 1]), 0 for each clip's first frame.
// Backward (BACKWARD): dx[k T + t] = scale (d[k T + t] (t > 0) - d[k T + t + 1] (t + 1 < T)).
// One invocation per element, in a grid-stride loop.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool BACKWARD = false;
layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) writeonly buffer D { float dst[]; };
layout(push_constant) uniform P { uint x_off, x_ld, d_off, d_ld, cols, frames, total; float scale; } p;
void main() {
  for (uint i = gl_GlobalInvocationID.x; i < p.total; i += gl_NumWorkGroups.x * gl_WorkGroupSize.x) {
    const uint r = i / p.cols, c = i % p.cols, t = r % p.frames;
    float v;
    if (BACKWARD) {
      const float own = t > 0 ? x[p.x_off + r * p.x_ld + c] : 0.0;
      const float next = t + 1 < p.frames ? x[p.x_off + (r + 1) * p.x_ld + c] : 0.0;
      v = p.scale * (own - next);
    } else {
      v = t == 0 ? 0.0 : p.scale * (x[p.x_off + r * p.x_ld + c] - x[p.x_off + (r - 1) * p.x_ld + c]);
    }
    dst[p.d_off + r * p.d_ld + c] = v;
  }
}
