#pragma once
// Inference with a trained model, written against nn::Backend like training: an encoder's
// latent means (or samples), AdaIN over content/style clip pairs, the decoder with an emotion
// label. Rows go through recorded plans in chunks (one plan per chunk size, replayed), so a
// clip of 100 frames and a workload of 100,000 run through the same few plans.
#include <map>
#include <memory>
#include <vector>

#include "host/model/vae.h"

namespace emovae::model {

// One content/style pair: rows [first, first + count) of the content latents and of the style
// latents; the mixed latents take the content segment's length.
struct LatentPair {
  uint32_t content_first, content_count;
  uint32_t style_first, style_count;
  float alpha;
};

class Generator {
 public:
  explicit Generator(Model& model, uint32_t max_chunk = 4096);
  ~Generator();

  // Latents (rows x latent) of feature rows (rows x features) through encoder `group` (style
  // VAE: 0 content, 1 style; evaluator: 0), each row conditioned on labels[row] (ignored by the
  // evaluator). The means, or with `sample` mu + sigma * eps from Philox (seed, chunk).
  std::vector<float> encode(const std::vector<float>& features, uint32_t group, const std::vector<uint32_t>& labels,
                            bool sample = false, uint64_t seed = 0);
  // Mixed latents of every pair, back to back in pair order.
  std::vector<float> mix(const std::vector<float>& content_latents, const std::vector<float>& style_latents,
                         const std::vector<LatentPair>& pairs);
  // Feature rows decoded from latent rows, each row conditioned on labels[row].
  std::vector<float> decode(const std::vector<float>& latents, const std::vector<uint32_t>& labels);

 private:
  struct EncodePlan;
  struct DecodePlan;
  EncodePlan& encode_plan(uint32_t group, uint32_t rows);
  DecodePlan& decode_plan(uint32_t rows);
  uint32_t chunk_rows(uint32_t remaining) const;

  Model& model_;
  uint32_t max_chunk_;
  std::map<std::pair<uint32_t, uint32_t>, std::unique_ptr<EncodePlan>> encode_plans_;
  std::map<uint32_t, std::unique_ptr<DecodePlan>> decode_plans_;
};

}  // namespace emovae::model
