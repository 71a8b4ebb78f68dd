#version 450
// Softmax cross-entropy of each row of logits against its label, and its gradient: one
// invocation per row (the classes are few), sums in order of the columns as the CPU's.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer L { float logits[]; };
layout(binding = 1) readonly buffer Y { float labels[]; };
layout(binding = 2) writeonly buffer D { float d[]; };
layout(binding = 3) writeonly buffer S { float loss[]; };
layout(push_constant) uniform P { uint l_off, l_ld, y_off, y_ld, d_off, d_ld, s_off, s_ld, rows, cols; float grad_scale; } p;
void main() {
  const uint r = gl_GlobalInvocationID.x;
  if (r >= p.rows) return;
  const uint row = p.l_off + r * p.l_ld;
  const float label = labels[p.y_off + r * p.y_ld];
  float top = logits[row];
  for (uint c = 1; c < p.cols; ++c) top = max(top, logits[row + c]);
  float sum = 0.0, picked = 0.0;
  for (uint c = 0; c < p.cols; ++c) {
    sum += exp(logits[row + c] - top);
    if (float(c) == label) picked = logits[row + c] - top;
  }
  for (uint c = 0; c < p.cols; ++c)
    d[p.d_off + r * p.d_ld + c] = p.grad_scale * (exp(logits[row + c] - top) / sum - (float(c) == label ? 1.0 : 0.0));
  loss[p.s_off + r * p.s_ld] = log(sum) - picked;
}
