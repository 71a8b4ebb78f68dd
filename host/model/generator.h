#pragma once
// Inference with a trained model, written against nn::Backend like training: an encoder's
// latent means (or samples), AdaIN over content/style clip pairs, the decoder with an emotion
// label. The clips of a call go to the device once, as one table its frames are gathered from
// (with each frame's window); rows then go through recorded plans in chunks (one plan per chunk
// size, replayed, recorded anew each call), so a clip of 100 frames and a workload of 100,000
// run through the same few plans.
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

// Clips given back to back as feature rows (frames x features): clip k holds frames[k] rows.
struct Clips {
  std::vector<float> features;
  std::vector<uint32_t> frames;
};

// Label weights of one label per row (rows x `labels`, one-hot), what decode and stylize take for
// one emotion a row; refuses a label that is not one of the model's.
std::vector<float> one_hot(const std::vector<uint32_t>& rows, uint32_t labels);

class Generator {
 public:
  explicit Generator(Model& model, uint32_t max_chunk = 4096);
  ~Generator();

  // Latents (frames x latent) of every frame of the clips through encoder `group` (style VAE: 0
  // content, 1 style; evaluator: 0), each frame conditioned on labels[frame] (ignored by the
  // evaluator) and seeing its window inside its own clip. The means, or with `sample`
  // mu + sigma * eps from Philox (seed, chunk).
  std::vector<float> encode(const Clips& clips, uint32_t group, const std::vector<uint32_t>& labels, bool sample = false,
                            uint64_t seed = 0);
  // Mixed latents of every pair, back to back in pair order.
  std::vector<float> mix(const std::vector<float>& content_latents, const std::vector<float>& style_latents,
                         const std::vector<LatentPair>& pairs);
  // Frames (rows x features) decoded from latent rows, each row conditioned on its label weights
  // (label_weights: rows x labels, a one-hot row for one emotion, a blend of two along an
  // emotion track): the middle frame of the window the decoder reconstructs around it. A
  // residual model changes given frames: row r is frame base_rows[r] of `base` (required there,
  // ignored else) plus gains[r] times the decoder's change (gains: one per row, or empty for 1).
  std::vector<float> decode(const std::vector<float>& latents, const std::vector<float>& label_weights,
                            const Clips* base = nullptr, const std::vector<uint32_t>* base_rows = nullptr,
                            const std::vector<float>& gains = {});
  // Temporal model (model/temporal.h): every clip's frames (rows x features) plus gains[row]
  // times the change the model writes, conditioned per frame on label_weights (rows x labels,
  // one-hot for one style; a content step takes the weights of its middle frame). A clip is cut
  // into clips of kTemporalClip frames every half clip (the last one ending on its last frame; a
  // shorter clip repeats its last frame), each stylised on its own; a frame's change is the mean
  // of its clips' changes weighted by a triangle that peaks at each one's middle, so that they
  // join without a step.
  std::vector<float> stylize(const Clips& clips, const std::vector<float>& label_weights, const std::vector<float>& gains);
  // Style-code model (model/style_code.h): the code of each clip (clips x code), the mean of
  // its pieces' codes (kStyleCodeClip frames every half piece, as stylize cuts them; a shorter
  // clip is one piece of its own frames rounded up to a multiple of kStyleCodeStride).
  std::vector<float> style_codes(const Clips& clips);
  // Every clip's frames plus gains[row] times the change the model writes with frame_codes
  // (rows x code: a style clip's code, a style's mean code, or a blend of them along the
  // clip; a piece takes its middle frame's), in pieces blended as stylize's (a clip shorter than
  // a piece: one piece of its own frames rounded up to a multiple of kStyleCodeStride).
  std::vector<float> stylize_with_codes(const Clips& clips, const std::vector<float>& frame_codes,
                                        const std::vector<float>& gains);

 private:
  struct EncodePlan;
  struct DecodePlan;
  struct StylizePlan;
  struct CodePlan;
  struct CodedPlan;
  // The clips on the device, and each frame's (row, first row, last row of its clip).
  struct Table {
    explicit Table(nn::Backend& b) : memory(b) {}
    nn::Allocations memory;
    nn::Tensor features;
    std::vector<uint32_t> references;
  };
  // A call's plans, by chunk size. Declared after the call's table, they are freed first.
  template <class Plan>
  using Plans = std::map<uint64_t, std::unique_ptr<Plan>>;  // by chunk size (and piece length)
  std::unique_ptr<Table> upload(const Clips& clips) const;
  EncodePlan& encode_plan(Plans<EncodePlan>& plans, const nn::Tensor& table, uint32_t group, uint32_t rows);
  DecodePlan& decode_plan(Plans<DecodePlan>& plans, const nn::Tensor* table, uint32_t rows);
  StylizePlan& stylize_plan(Plans<StylizePlan>& plans, const nn::Tensor& table, uint32_t clips);
  CodePlan& code_plan(Plans<CodePlan>& plans, const nn::Tensor& table, uint32_t clips, uint32_t frames);
  CodedPlan& coded_plan(Plans<CodedPlan>& plans, const nn::Tensor& table, uint32_t clips, uint32_t frames);
  uint32_t chunk_rows(uint32_t remaining) const;
  // Indices rows [first, first + count) of `references` into an index tensor of `rows` rows.
  void write_references(const nn::Tensor& index, const std::vector<uint32_t>& references, uint32_t first,
                        uint32_t count) const;

  Model& model_;
  uint32_t max_chunk_;
};

}  // namespace emovae::model
