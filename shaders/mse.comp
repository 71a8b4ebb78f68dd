#version 450
// Row r of y against row (r mod target_rows) of target: the row's squared error and the
// gradient grad_scale * 2 (y - t), times (1 - y^2) for a tanh output. One invocation per row.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer Yb { float y[]; };
layout(binding = 1) readonly buffer T { float t[]; };
layout(binding = 2) writeonly buffer D { float dy[]; };
layout(binding = 3) writeonly buffer S { float sq_rows[]; };
layout(push_constant) uniform P {
  uint y_off, y_ld, t_off, t_ld, t_rows, d_off, d_ld, s_off, s_ld, rows, cols;
  float grad_scale;
  uint through_tanh;
} p;
void main() {
  uint r = gl_GlobalInvocationID.x;
  if (r >= p.rows) return;
  uint trow = p.t_off + (r % p.t_rows) * p.t_ld;
  float sum = 0.0;
  for (uint c = 0; c < p.cols; ++c) {
    float v = y[p.y_off + r * p.y_ld + c];
    float diff = v - t[trow + c];
    sum += diff * diff;
    float grad = p.grad_scale * 2.0 * diff;
    if (p.through_tanh != 0u) grad *= 1.0 - v * v;
    dy[p.d_off + r * p.d_ld + c] = grad;
  }
  sq_rows[p.s_off + r * p.s_ld] = sum;
}
