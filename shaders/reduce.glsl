// Sums over REDUCE_LANES invocations in a fixed tree: lane t (gl_LocalInvocationID.x) holds the
// sum of its own terms (t, t + REDUCE_LANES, ... in turn), then pairs are added at strides
// REDUCE_LANES / 2, ..., 1 in shared memory. A workgroup holds REDUCE_ROWS such trees side by
// side (gl_LocalInvocationID.y picks one). No atomics and no subgroup operations: the result is
// the same on every run and every device, whatever its subgroup size, and the CPU reference
// (tree_sum in host/nn/cpu_backend.cpp) adds in this order too. Every invocation of the
// workgroup must call reduce_sum (it holds barriers).
#ifndef REDUCE_LANES
#define REDUCE_LANES 64
#endif
#ifndef REDUCE_ROWS
#define REDUCE_ROWS 1
#endif
layout(local_size_x = REDUCE_LANES, local_size_y = REDUCE_ROWS) in;
shared float reduce_partial[REDUCE_ROWS][REDUCE_LANES];

float reduce_sum(float own) {
  const uint t = gl_LocalInvocationID.x, row = gl_LocalInvocationID.y;
  reduce_partial[row][t] = own;
  barrier();
  for (uint stride = REDUCE_LANES / 2; stride > 0; stride >>= 1) {
    if (t < stride) reduce_partial[row][t] += reduce_partial[row][t + stride];
    barrier();
  }
  const float total = reduce_partial[row][0];
  barrier();  // before a next reduce_sum overwrites reduce_partial
  return total;
}
