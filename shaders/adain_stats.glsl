// Mean and sqrt(biased variance + eps) of column c over `rows` rows, in two passes through
// reduce.glsl's tree (the CPU reference's column_stats adds in the same order).
#define EMOVAE_COLUMN_STATS(buf, off, ld, rows, c, eps, mean_out, sigma_out)              \
  {                                                                                      \
    float own_ = 0.0;                                                                    \
    for (uint r_ = gl_LocalInvocationID.x; r_ < rows; r_ += REDUCE_LANES) own_ += buf[off + r_ * ld + c]; \
    mean_out = reduce_sum(own_) / float(rows);                                           \
    own_ = 0.0;                                                                          \
    for (uint r_ = gl_LocalInvocationID.x; r_ < rows; r_ += REDUCE_LANES) {              \
      const float d_ = buf[off + r_ * ld + c] - mean_out;                                \
      own_ += d_ * d_;                                                                   \
    }                                                                                    \
    sigma_out = sqrt(reduce_sum(own_) / float(rows) + eps);                              \
  }
