// Mean and sqrt(biased variance + eps) of column c of the `frames` rows from row `first`, in two
// passes in order of the frames (the CPU reference's clip_stats adds in this order).
#define EMOVAE_CLIP_STATS(buf, off, ld, first, frames, c, eps, mean_out, sigma_out) \
  {                                                                                \
    float sum_ = 0.0;                                                              \
    for (uint t_ = 0; t_ < frames; ++t_) sum_ += buf[off + (first + t_) * ld + c]; \
    mean_out = sum_ / float(frames);                                               \
    sum_ = 0.0;                                                                    \
    for (uint t_ = 0; t_ < frames; ++t_) {                                         \
      const float d_ = buf[off + (first + t_) * ld + c] - mean_out;                \
      sum_ += d_ * d_;                                                             \
    }                                                                              \
    sigma_out = sqrt(sum_ / float(frames) + eps);                                  \
  }
