// C[g](i, j) = epilogue( sum_r A[g](i, r) * B[g](r, j) ),  i < M, j < N, r < K, g = workgroup z.
// The body of the gemm_t*.comp variants, which define TM x TN, the block of C one invocation
// computes in registers. Loops over the block are unrolled by the preprocessor so that every
// array index is a constant: lavapipe keeps constant-indexed arrays in registers, but moves
// arrays indexed by a loop counter to scratch memory.
//
// A and B are read through vec4 texel fetches (lavapipe gathers texels without a per-lane loop;
// storage-buffer loads with invocation-dependent addresses take a slow path there). Each operand
// is contiguous either along r or along its other index (specialization constants), which
// covers Y = X W^T, dX = dY W and dW = dY^T X without transposes in memory. Rows of every operand
// are padded to a multiple of 4 floats; reads past K are masked (padding may hold anything),
// reads past M or N only feed outputs that are never written. C is written in vec4s through a
// storage texel buffer where all four columns belong to it, and element by element through a
// storage buffer in a last, partial quad: nothing beside C (a column-range view) is touched.
//
// With SHARED_TILES (the GPU variant) a BQ x BQ workgroup computes a 4BQ x 4BQ block of C (BQ
// 16 or 8: 64 x 64 or 32 x 32, chosen per shape so the grid fills the device), each invocation
// 4 x 4 outputs of it, from chunks of 16 values of r that the workgroup first stages in shared
// memory: every operand value is fetched once per workgroup instead of once per invocation.
// SPLITS > 1 cuts the reduction into that many slices, one workgroup layer each (z = group *
// SPLITS + slice), each writing its partial block to its own layer of C: the weight gradients,
// whose r is the batch, have few output blocks and a long r. gemm_split_sum adds the layers in
// a fixed order. (On lavapipe shared memory and barriers are slow; it uses the register blocks.)
//
// The epilogue is a specialization constant, not a push constant: lavapipe runs both sides of
// every branch under an execution mask, so a run-time mode would pay for the tanh, the bias and
// the mask fetches of every mode in every dispatch.

#define REPEAT1(X) X(0)
#define REPEAT2(X) X(0) X(1)
#define REPEAT4(X) REPEAT2(X) X(2) X(3)
#define REPEAT8(X) REPEAT4(X) X(4) X(5) X(6) X(7)
#define REPEAT16(X) REPEAT8(X) X(8) X(9) X(10) X(11) X(12) X(13) X(14) X(15)
// Loops nested inside FOR_ROWS use their own macros: a macro does not expand inside itself.
#define INNER1(X) X(0)
#define INNER2(X) X(0) X(1)
#define INNER4(X) INNER2(X) X(2) X(3)
// FOR_ROWS: ii < TM; FOR_COLS: jj < TN; FOR_ROW_QUADS: t < TM / 4; FOR_QUADS: t < TN / 4.
// (glslang's preprocessor does not rescan a computed macro name.)
#if TM == 4
#define FOR_ROWS(X) REPEAT4(X)
#define FOR_ROW_QUADS(X) REPEAT1(X)
#elif TM == 8
#define FOR_ROWS(X) REPEAT8(X)
#define FOR_ROW_QUADS(X) REPEAT2(X)
#elif TM == 16
#define FOR_ROWS(X) REPEAT16(X)
#define FOR_ROW_QUADS(X) REPEAT4(X)
#endif
#if TN == 4
#define FOR_COLS(X) REPEAT4(X)
#define FOR_QUADS(X) INNER1(X)
#elif TN == 8
#define FOR_COLS(X) REPEAT8(X)
#define FOR_QUADS(X) INNER2(X)
#elif TN == 16
#define FOR_COLS(X) REPEAT16(X)
#define FOR_QUADS(X) INNER4(X)
#endif

#if SHARED_TILES
layout(local_size_x_id = 0, local_size_y_id = 4) in;  // BQ x BQ invocations
layout(constant_id = 5) const uint SPLITS = 1;
const uint KC = 16, MAX_BQ = 16;     // r per chunk; the largest workgroup side
#define BQ gl_WorkGroupSize.x
shared vec4 a_tile[KC][MAX_BQ];      // a_tile[k][q] = A(block rows 4q .. 4q + 3, r0 + k)
shared vec4 b_tile[KC][MAX_BQ];      // b_tile[k][q] = B(r0 + k, block columns 4q .. 4q + 3)
#else
layout(local_size_x_id = 0) in;
#endif
layout(constant_id = 1) const bool A_ALONG_R = true;  // A(i, r) at i*lda + r, else r*lda + i
layout(constant_id = 2) const bool B_ALONG_R = true;  // B(r, j) at j*ldb + r, else r*ldb + j
layout(constant_id = 3) const uint MODE = 0;         // the epilogue: STORE ... MASK_LEAKY below
layout(constant_id = 6) const float LEAKY_SLOPE = 0.0;  // nn::kLeakyReluSlope, for the *_LEAKY modes

layout(binding = 0) uniform samplerBuffer A;
layout(binding = 1) uniform samplerBuffer B;
layout(binding = 2, rgba32f) uniform writeonly imageBuffer C;
layout(binding = 3) uniform samplerBuffer Bias;  // bias, for the BIAS* modes
layout(binding = 4) uniform samplerBuffer Aux;   // activation output, for MASK_RELU and MASK_LEAKY
layout(binding = 5) writeonly buffer DBbuf { float DB[]; };  // bias gradient, for BIAS_GRAD
layout(binding = 6) writeonly buffer Cbuf { float Cs[]; };   // C, for a last quad of fewer than 4 columns

layout(push_constant) uniform P {
  uint M, N, K;
  uint a_off, lda, a_gs;
  uint b_off, ldb, b_gs;
  uint c_off, ldc, c_gs;
  uint bias_off, bias_gs;
  uint aux_off, aux_ld, aux_gs;
  uint db_off, cs_off;  // offsets inside the storage bindings of DB and C
} p;

const uint STORE = 0, BIAS = 1, BIAS_RELU = 2, BIAS_TANH = 3, MASK_RELU = 4, BIAS_GRAD = 5, BIAS_LEAKY = 6,
           MASK_LEAKY = 7;

vec4 acc[TM][TN / 4];  // acc[ii][t] = C(i0 + ii, j0 + 4t .. 4t + 3)
float row_sum[TM];     // sum_r A(i, r): the bias gradient when A = dY^T
#define ZERO_QUAD(t) acc[II][t] = vec4(0.0);
#define ZERO_ROW(ii) { const uint II = ii; FOR_QUADS(ZERO_QUAD) row_sum[ii] = 0.0; }

#if SHARED_TILES
// Stages operand X (A or B) for r0 .. r0 + 15 (up to r_end) of the block whose rows of A
// (columns of B) start at `first` into TILE: 16 BQ vec4 loads, taken by the invocations in
// turn (reads at or past r_end are zeros). Along r, load t takes row t / 4 and the quad of r
// t % 4; across r, r t / BQ and the quad of rows t % BQ.
#define STAGE(TILE, X, ALONG_R, base, ld, first)                                                     \
  for (uint t = gl_LocalInvocationIndex; t < 16 * BQ; t += BQ * BQ) {                               \
    if (ALONG_R) {                                                                                  \
      const uint row = t >> 2, r = r0 + 4 * (t & 3);                                                \
      const vec4 v = mix(vec4(0.0), texelFetch(X, int((base + (first + row) * ld + r) >> 2)),      \
                         lessThan(uvec4(r) + uvec4(0, 1, 2, 3), uvec4(r_end)));                     \
      for (uint c = 0; c < 4; ++c) TILE[4 * (t & 3) + c][row >> 2][row & 3] = v[c];                  \
    } else {                                                                                        \
      const uint r = r0 + t / BQ, q = t % BQ;                                                       \
      TILE[t / BQ][q] = r < r_end ? texelFetch(X, int((base + r * ld + first + 4 * q) >> 2)) : vec4(0.0); \
    }                                                                                               \
  }

void stage(uint a_base, uint b_base, uint bi, uint bj, uint r0, uint r_end) {
  STAGE(a_tile, A, A_ALONG_R, a_base, p.lda, bi)
  STAGE(b_tile, B, B_ALONG_R, b_base, p.ldb, bj)
}
#else
vec4 a[TM];          // a[ii] = A(i0 + ii, r .. r + 3)
vec4 bt[4][TN / 4];  // bt[q][t] = B(r + q, j0 + 4t .. 4t + 3)

// Texel indices of the block's rows (along r) or of its quads of rows (across r; the first
// TM / 4 entries), and the same for B's columns, computed once before the loop: lavapipe's
// compiler hoists nothing out of loops.
int a_idx[TM];
int b_idx[TN];

void init_idx(uint a_base, uint i0, uint b_base, uint j0) {
#define INIT_A(ii) a_idx[ii] = int((A_ALONG_R ? a_base + (i0 + ii) * p.lda : a_base + i0 + 4 * ii) >> 2);
  FOR_ROWS(INIT_A)
#define INIT_B(jj) b_idx[jj] = int((B_ALONG_R ? b_base + (j0 + jj) * p.ldb : b_base + j0 + 4 * jj) >> 2);
  FOR_COLS(INIT_B)
}

void load_a(uint r, bvec4 live) {
  if (A_ALONG_R) {
    const int r4 = int(r >> 2);
#define LOAD_A_ROW(ii) a[ii] = mix(vec4(0.0), texelFetch(A, a_idx[ii] + r4), live);
    FOR_ROWS(LOAD_A_ROW)
  } else {
    const int ld4 = int(p.lda >> 2), o0 = int(r) * ld4;
#define LOAD_A_QUAD(t)                                                        \
  {                                                                           \
    vec4 v0 = live.x ? texelFetch(A, a_idx[t] + o0) : vec4(0.0);              \
    vec4 v1 = live.y ? texelFetch(A, a_idx[t] + o0 + ld4) : vec4(0.0);        \
    vec4 v2 = live.z ? texelFetch(A, a_idx[t] + o0 + 2 * ld4) : vec4(0.0);    \
    vec4 v3 = live.w ? texelFetch(A, a_idx[t] + o0 + 3 * ld4) : vec4(0.0);    \
    a[4 * t + 0] = vec4(v0.x, v1.x, v2.x, v3.x);                       \
    a[4 * t + 1] = vec4(v0.y, v1.y, v2.y, v3.y);                       \
    a[4 * t + 2] = vec4(v0.z, v1.z, v2.z, v3.z);                       \
    a[4 * t + 3] = vec4(v0.w, v1.w, v2.w, v3.w);                       \
  }
    FOR_ROW_QUADS(LOAD_A_QUAD)
  }
}

void load_b(uint r, bvec4 live) {
  if (B_ALONG_R) {
    const int r4 = int(r >> 2);
#define LOAD_B_COL(jj)                                                  \
  {                                                                     \
    const vec4 v = mix(vec4(0.0), texelFetch(B, b_idx[jj] + r4), live); \
    bt[0][jj / 4][jj % 4] = v.x;                                        \
    bt[1][jj / 4][jj % 4] = v.y;                                        \
    bt[2][jj / 4][jj % 4] = v.z;                                        \
    bt[3][jj / 4][jj % 4] = v.w;                                        \
  }
    FOR_COLS(LOAD_B_COL)
  } else {
    const int ld4 = int(p.ldb >> 2), o0 = int(r) * ld4;
#define LOAD_B_QUAD(t)                                                               \
  bt[0][t] = live.x ? texelFetch(B, b_idx[t] + o0) : vec4(0.0);                      \
  bt[1][t] = live.y ? texelFetch(B, b_idx[t] + o0 + ld4) : vec4(0.0);                \
  bt[2][t] = live.z ? texelFetch(B, b_idx[t] + o0 + 2 * ld4) : vec4(0.0);            \
  bt[3][t] = live.w ? texelFetch(B, b_idx[t] + o0 + 3 * ld4) : vec4(0.0);
    FOR_QUADS(LOAD_B_QUAD)
  }
}

// acc[ii][t] += sum_q A(i0 + ii, r + q) * B(r + q, j0 + 4t .. 4t + 3): each fma() is one
// instruction on a GPU (lavapipe splits it into a multiply and an add).
#define FMA_QUAD(t)                                   \
  acc[II][t] = fma(vec4(a[II].x), bt[0][t], acc[II][t]); \
  acc[II][t] = fma(vec4(a[II].y), bt[1][t], acc[II][t]); \
  acc[II][t] = fma(vec4(a[II].z), bt[2][t], acc[II][t]); \
  acc[II][t] = fma(vec4(a[II].w), bt[3][t], acc[II][t]);
#define FMA_ROW(ii) { const uint II = ii; FOR_QUADS(FMA_QUAD) }
#define SUM_ROW(ii) row_sum[ii] += (a[ii].x + a[ii].y) + (a[ii].z + a[ii].w);
#endif

void main() {
#if SHARED_TILES
  const uint g = gl_WorkGroupID.z / SPLITS, slice = gl_WorkGroupID.z % SPLITS;
#else
  const uint g = gl_WorkGroupID.z;
#endif
  const uint a_base = p.a_off + g * p.a_gs;
  const uint b_base = p.b_off + g * p.b_gs;
  FOR_ROWS(ZERO_ROW)
#if SHARED_TILES
  const uint bi = gl_WorkGroupID.x * 4 * BQ, bj = gl_WorkGroupID.y * 4 * BQ;
  const uint i0 = bi + gl_LocalInvocationID.y * TM;
  const uint j0 = bj + gl_LocalInvocationID.x * TN;
  const uint per_slice = (p.K + SPLITS * KC - 1) / (SPLITS * KC) * KC;  // whole chunks per slice
  const uint r_begin = min(p.K, slice * per_slice), r_end = min(p.K, r_begin + per_slice);
  for (uint r0 = r_begin; r0 < r_end; r0 += KC) {  // the same trip count in every invocation
    stage(a_base, b_base, bi, bj, r0, r_end);
    barrier();
    for (uint k = 0; k < KC; ++k) {
      const vec4 a_col = a_tile[k][gl_LocalInvocationID.y];  // A(i0 .. i0 + 3, r0 + k)
      const vec4 b_row = b_tile[k][gl_LocalInvocationID.x];  // B(r0 + k, j0 .. j0 + 3)
#define FMA_SHARED(ii) acc[ii][0] = fma(vec4(a_col[ii]), b_row, acc[ii][0]); \
                       if (MODE == BIAS_GRAD) row_sum[ii] += a_col[ii];
      FOR_ROWS(FMA_SHARED)
    }
    barrier();
  }
#else
  const uint i0 = gl_GlobalInvocationID.x * TM;
  const uint j0 = gl_WorkGroupID.y * TN;  // one column block per workgroup: B's addresses are uniform
  if (i0 >= p.M || j0 >= p.N) return;
  init_idx(a_base, i0, b_base, j0);

  const uint k_full = p.K & ~3u;
  for (uint r = 0; r < k_full; r += 4) {
    load_a(r, bvec4(true));
    load_b(r, bvec4(true));
    FOR_ROWS(FMA_ROW)
    if (MODE == BIAS_GRAD) { FOR_ROWS(SUM_ROW) }
  }
  if (k_full < p.K) {  // the last, partial group of 4 along r
    const bvec4 live = lessThan(uvec4(k_full) + uvec4(0, 1, 2, 3), uvec4(p.K));
    load_a(k_full, live);
    load_b(k_full, live);
    FOR_ROWS(FMA_ROW)
    if (MODE == BIAS_GRAD) { FOR_ROWS(SUM_ROW) }
  }
#endif

  const uint layer = gl_WorkGroupID.z;  // the group, or (SPLITS > 1) the group's slice: C's layer
  const uint c_base = p.c_off + layer * p.c_gs;
  const bool has_bias = MODE == BIAS || MODE == BIAS_RELU || MODE == BIAS_TANH || MODE == BIAS_LEAKY;
#define STORE_QUAD(t)                                                                                  \
  {                                                                                                    \
    const uint j = j0 + 4 * t;                                                                         \
    if (j < p.N) {                                                                                     \
      vec4 v = acc[II][t];                                                                             \
      if (has_bias) v += texelFetch(Bias, int((p.bias_off + g * p.bias_gs + j) >> 2));                 \
      if (MODE == BIAS_RELU) v = max(v, vec4(0.0));                                                  \
      if (MODE == BIAS_TANH) v = tanh(v);                                                            \
      if (MODE == BIAS_LEAKY) v = max(v, LEAKY_SLOPE * v);                                           \
      if (MODE == MASK_RELU || MODE == MASK_LEAKY)                                                   \
        v = mix(MODE == MASK_LEAKY ? LEAKY_SLOPE * v : vec4(0.0), v,                                 \
                greaterThan(texelFetch(Aux, int((p.aux_off + g * p.aux_gs + i * p.aux_ld + j) >> 2)), vec4(0.0))); \
      if (j + 4u <= p.N)                                                                               \
        imageStore(C, int((c_base + i * p.ldc + j) >> 2), v);                                          \
      else                                                                                             \
        for (uint l = 0u; l < p.N - j; ++l) Cs[p.cs_off + layer * p.c_gs + i * p.ldc + j + l] = v[l];  \
    }                                                                                                  \
  }
#define STORE_ROW(ii)                                          \
  {                                                            \
    const uint II = ii;                                        \
    const uint i = i0 + ii;                                    \
    if (i < p.M && j0 < p.N) {                                 \
      FOR_QUADS(STORE_QUAD)                                    \
      if (MODE == BIAS_GRAD && j0 == 0) DB[p.db_off + layer * p.bias_gs + i] = row_sum[ii]; \
    }                                                          \
  }
  FOR_ROWS(STORE_ROW)
}
