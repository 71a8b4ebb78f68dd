// C[g](i, j) = epilogue( sum_r A[g](i, r) * B[g](r, j) ),  i < M, j < N, r < K, g = workgroup z.
// The body of gemm_t4/t8/t16.comp, which set TILE: one invocation computes a TILE x TILE block
// of C in registers. Loops over the block are unrolled by the preprocessor so that every array
// index is a constant: lavapipe keeps constant-indexed arrays in registers, but moves arrays
// indexed by a loop counter to scratch memory.
//
// A and B are read through vec4 texel fetches (lavapipe gathers texels without a per-lane loop;
// storage-buffer loads with invocation-dependent addresses take a slow path there). Each operand
// is contiguous either along r or along its other index (specialization constants), which
// covers Y = X W^T, dX = dY W and dW = dY^T X without transposes in memory. Rows of every operand
// are padded to a multiple of 4 floats; reads past K are masked (padding may hold anything),
// reads past M or N only feed outputs that are never written. C is written in whole vec4s
// through a storage texel buffer: the padding of each row of C, up to the next multiple of 4, is
// overwritten with zeros.
#extension GL_EXT_control_flow_attributes : require

#if TILE == 16
#define FOR_TILE(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11) X(12) X(13) X(14) X(15)
#define FOR_QUAD(X) X(0) X(1) X(2) X(3)
#elif TILE == 8
#define FOR_TILE(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7)
#define FOR_QUAD(X) X(0) X(1)
#else
#define FOR_TILE(X) X(0) X(1) X(2) X(3)
#define FOR_QUAD(X) X(0)
#endif

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool A_ALONG_R = true;  // A(i, r) at i*lda + r, else r*lda + i
layout(constant_id = 2) const bool B_ALONG_R = true;  // B(r, j) at j*ldb + r, else r*ldb + j

layout(binding = 0) uniform samplerBuffer A;
layout(binding = 1) uniform samplerBuffer B;
layout(binding = 2, rgba32f) uniform writeonly imageBuffer C;
layout(binding = 3) uniform samplerBuffer Bias;  // bias, for the BIAS* modes
layout(binding = 4) uniform samplerBuffer Aux;   // activation output, for MASK_RELU
layout(binding = 5) writeonly buffer DBbuf { float DB[]; };  // bias gradient, for BIAS_GRAD

layout(push_constant) uniform P {
  uint M, N, K;
  uint a_off, lda, a_gs;
  uint b_off, ldb, b_gs;
  uint c_off, ldc, c_gs;
  uint bias_off, bias_gs;
  uint aux_off, aux_ld, aux_gs;
  uint mode;
} p;

const uint STORE = 0, BIAS = 1, BIAS_RELU = 2, BIAS_TANH = 3, MASK_RELU = 4, BIAS_GRAD = 5;

vec4 acc[TILE][TILE / 4];  // acc[ii][t] = C(i0 + ii, j0 + 4t .. 4t + 3)
vec4 a[TILE];              // a[ii] = A(i0 + ii, r .. r + 3)
vec4 b[TILE];              // b[jj] = B(r .. r + 3, j0 + jj)
float row_sum[TILE];       // sum_r A(i, r): the bias gradient when A = dY^T

void load_a(uint base, uint i0, uint r, bvec4 live) {
  if (A_ALONG_R) {
#define LOAD_A_ROW(ii) a[ii] = mix(vec4(0.0), texelFetch(A, int((base + (i0 + ii) * p.lda + r) >> 2)), live);
    FOR_TILE(LOAD_A_ROW)
  } else {
#define LOAD_A_QUAD(t)                                                                              \
  {                                                                                                 \
    vec4 v0 = live.x ? texelFetch(A, int((base + (r + 0) * p.lda + i0 + 4 * t) >> 2)) : vec4(0.0); \
    vec4 v1 = live.y ? texelFetch(A, int((base + (r + 1) * p.lda + i0 + 4 * t) >> 2)) : vec4(0.0); \
    vec4 v2 = live.z ? texelFetch(A, int((base + (r + 2) * p.lda + i0 + 4 * t) >> 2)) : vec4(0.0); \
    vec4 v3 = live.w ? texelFetch(A, int((base + (r + 3) * p.lda + i0 + 4 * t) >> 2)) : vec4(0.0); \
    a[4 * t + 0] = vec4(v0.x, v1.x, v2.x, v3.x);                                                   \
    a[4 * t + 1] = vec4(v0.y, v1.y, v2.y, v3.y);                                                   \
    a[4 * t + 2] = vec4(v0.z, v1.z, v2.z, v3.z);                                                   \
    a[4 * t + 3] = vec4(v0.w, v1.w, v2.w, v3.w);                                                   \
  }
    FOR_QUAD(LOAD_A_QUAD)
  }
}

void load_b(uint base, uint j0, uint r, bvec4 live) {
  if (B_ALONG_R) {
#define LOAD_B_COL(jj) b[jj] = mix(vec4(0.0), texelFetch(B, int((base + (j0 + jj) * p.ldb + r) >> 2)), live);
    FOR_TILE(LOAD_B_COL)
  } else {
#define LOAD_B_QUAD(t)                                                                              \
  {                                                                                                 \
    vec4 v0 = live.x ? texelFetch(B, int((base + (r + 0) * p.ldb + j0 + 4 * t) >> 2)) : vec4(0.0); \
    vec4 v1 = live.y ? texelFetch(B, int((base + (r + 1) * p.ldb + j0 + 4 * t) >> 2)) : vec4(0.0); \
    vec4 v2 = live.z ? texelFetch(B, int((base + (r + 2) * p.ldb + j0 + 4 * t) >> 2)) : vec4(0.0); \
    vec4 v3 = live.w ? texelFetch(B, int((base + (r + 3) * p.ldb + j0 + 4 * t) >> 2)) : vec4(0.0); \
    b[4 * t + 0] = vec4(v0.x, v1.x, v2.x, v3.x);                                                   \
    b[4 * t + 1] = vec4(v0.y, v1.y, v2.y, v3.y);                                                   \
    b[4 * t + 2] = vec4(v0.z, v1.z, v2.z, v3.z);                                                   \
    b[4 * t + 3] = vec4(v0.w, v1.w, v2.w, v3.w);                                                   \
  }
    FOR_QUAD(LOAD_B_QUAD)
  }
}

// acc[ii][t] += sum_q a[ii][q] * (b[4t][q], b[4t+1][q], b[4t+2][q], b[4t+3][q])
#define FMA_QUAD(t) acc[II][t] += vec4(dot(a[II], b[4 * t]), dot(a[II], b[4 * t + 1]), dot(a[II], b[4 * t + 2]), dot(a[II], b[4 * t + 3]));
#define FMA_ROW(ii) { const uint II = ii; FOR_QUAD(FMA_QUAD) }
#define ZERO_ROW(ii) { const uint II = ii; FOR_QUAD(ZERO_QUAD) row_sum[ii] = 0.0; }
#define ZERO_QUAD(t) acc[II][t] = vec4(0.0);
#define SUM_ROW(ii) row_sum[ii] += (a[ii].x + a[ii].y) + (a[ii].z + a[ii].w);

void main() {
  const uint g = gl_WorkGroupID.z;
  const uint i0 = gl_GlobalInvocationID.x * TILE;
  const uint j0 = gl_WorkGroupID.y * TILE;  // one column block per workgroup: B's addresses are uniform
  if (i0 >= p.M || j0 >= p.N) return;
  const uint a_base = p.a_off + g * p.a_gs;
  const uint b_base = p.b_off + g * p.b_gs;
  FOR_TILE(ZERO_ROW)

  const uint k_full = p.K & ~3u;
  for (uint r = 0; r < k_full; r += 4) {
    load_a(a_base, i0, r, bvec4(true));
    load_b(b_base, j0, r, bvec4(true));
    FOR_TILE(FMA_ROW)
    if (p.mode == BIAS_GRAD) { FOR_TILE(SUM_ROW) }
  }
  if (k_full < p.K) {  // the last, partial group of 4 along r
    const bvec4 live = lessThan(uvec4(k_full) + uvec4(0, 1, 2, 3), uvec4(p.K));
    load_a(a_base, i0, k_full, live);
    load_b(b_base, j0, k_full, live);
    FOR_TILE(FMA_ROW)
    if (p.mode == BIAS_GRAD) { FOR_TILE(SUM_ROW) }
  }

  const uint c_base = p.c_off + g * p.c_gs;
  const bool has_bias = p.mode == BIAS || p.mode == BIAS_RELU || p.mode == BIAS_TANH;
#define STORE_QUAD(t)                                                                                  \
  {                                                                                                    \
    const uint j = j0 + 4 * t;                                                                         \
    if (j < p.N) {                                                                                     \
      vec4 v = acc[II][t];                                                                             \
      if (has_bias) v += texelFetch(Bias, int((p.bias_off + g * p.bias_gs + j) >> 2));                 \
      if (p.mode == BIAS_RELU) v = max(v, vec4(0.0));                                                  \
      if (p.mode == BIAS_TANH) v = tanh(v);                                                            \
      if (p.mode == MASK_RELU)                                                                         \
        v = mix(vec4(0.0), v, greaterThan(texelFetch(Aux, int((p.aux_off + g * p.aux_gs + i * p.aux_ld + j) >> 2)), vec4(0.0))); \
      imageStore(C, int((c_base + i * p.ldc + j) >> 2),                                                \
                 mix(vec4(0.0), v, lessThan(uvec4(j) + uvec4(0, 1, 2, 3), uvec4(p.N))));                \
    }                                                                                                  \
  }
#define STORE_ROW(ii)                                          \
  {                                                            \
    const uint II = ii;                                        \
    const uint i = i0 + ii;                                    \
    if (i < p.M) {                                             \
      FOR_QUAD(STORE_QUAD)                                     \
      if (p.mode == BIAS_GRAD && j0 == 0) DB[p.bias_off + g * p.bias_gs + i] = row_sum[ii]; \
    }                                                          \
  }
  FOR_TILE(STORE_ROW)
}
