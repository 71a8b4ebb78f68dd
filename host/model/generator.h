#pragma once
// Inference with a trained model, written against nn::Backend like training: an encoder's
// latent means (or samples), AdaIN over content/style clip pairs, the decoder with an emotion
// label. The clips of a call go to the device once, as one table its frames are gathered from
// (with each frame's window); rows then go through recorded plans in chunks (one plan per chunk
// size, replayed), so a clip of 100 frames and a workload of 100,000 run through the same few
// plans.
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

  // Latents (frames x latent) of clips given back to back as feature rows (frames x features;
  // clip k has clip_frames[k] rows), through encoder `group` (style VAE: 0 content, 1 style;
  // evaluator: 0), each frame conditioned on labels[frame] (ignored by the evaluator) and seeing
  // its window inside its own clip. The means, or with `sample` mu + sigma * eps from Philox
  // (seed, chunk).
  std::vector<float> encode(const std::vector<float>& features, const std::vector<uint32_t>& clip_frames,
                            uint32_t group, const std::vector<uint32_t>& labels, bool sample = false, uint64_t seed = 0);
  // Mixed latents of every pair, back to back in pair order.
  std::vector<float> mix(const std::vector<float>& content_latents, const std::vector<float>& style_latents,
                         const std::vector<LatentPair>& pairs);
  // Frames (rows x features) decoded from latent rows, each row conditioned on labels[row]: the
  // middle frame of the window the decoder reconstructs around it.
  std::vector<float> decode(const std::vector<float>& latents, const std::vector<uint32_t>& labels);

 private:
  struct EncodePlan;
  struct DecodePlan;
  EncodePlan& encode_plan(const nn::Tensor& table, uint32_t group, uint32_t rows);
  DecodePlan& decode_plan(uint32_t rows);
  uint32_t chunk_rows(uint32_t remaining) const;

  Model& model_;
  uint32_t max_chunk_;
  // Encode plans read one call's table: they live for that call.
  std::map<std::pair<uint32_t, uint32_t>, std::unique_ptr<EncodePlan>> encode_plans_;
  std::map<uint32_t, std::unique_ptr<DecodePlan>> decode_plans_;
};

}  // namespace emovae::model
