// Per-column mean and sqrt(biased variance + eps) over `rows` rows, summed sequentially (the
// CPU reference sums in the same order).
#define EMOVAE_COLUMN_STATS(buf, off, ld, rows, c, eps, mean_out, sigma_out) \
  {                                                                         \
    float sum_ = 0.0;                                                       \
    for (uint r_ = 0; r_ < rows; ++r_) sum_ += buf[off + r_ * ld + c];      \
    mean_out = sum_ / float(rows);                                          \
    float sq_ = 0.0;                                                        \
    for (uint r_ = 0; r_ < rows; ++r_) {                                    \
      float d_ = buf[off + r_ * ld + c] - mean_out;                         \
      sq_ += d_ * d_;                                                       \
    }                                                                       \
    sigma_out = sqrt(sq_ / float(rows) + eps);                              \
  }
