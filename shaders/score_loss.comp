#version 450
// Row r's score of its label through the loss (nn::ScoreLoss: 0 hinge on real clips, relu(1 - s);
// 1 hinge on generated ones, relu(1 + s); 2 the generator's, -s), and its gradient at that
// column (0 elsewhere). One invocation per row.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer S { float scores[]; };
layout(binding = 1) readonly buffer Y { float labels[]; };
layout(binding = 2) writeonly buffer D { float d[]; };
layout(binding = 3) writeonly buffer L { float loss[]; };
layout(push_constant) uniform P {
  uint s_off, s_ld, y_off, y_ld, d_off, d_ld, l_off, l_ld, rows, cols, kind;
  float grad_scale;
} p;
void main() {
  const uint r = gl_GlobalInvocationID.x;
  if (r >= p.rows) return;
  const uint label = uint(labels[p.y_off + r * p.y_ld]);
  const float s = scores[p.s_off + r * p.s_ld + label];
  float value, slope;
  if (p.kind == 0u) {
    value = max(1.0 - s, 0.0);
    slope = s < 1.0 ? -1.0 : 0.0;
  } else if (p.kind == 1u) {
    value = max(1.0 + s, 0.0);
    slope = s > -1.0 ? 1.0 : 0.0;
  } else {
    value = -s;
    slope = -1.0;
  }
  for (uint c = 0; c < p.cols; ++c) d[p.d_off + r * p.d_ld + c] = c == label ? p.grad_scale * slope : 0.0;
  loss[p.l_off + r * p.l_ld] = value;
}
