#pragma once
// Everything that defines a model, with the paper's values as defaults (docs/method.md).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "host/data/styles.h"

namespace emovae::model {

// - StyleVae: the paper's style-transfer VAE of frames (model/vae.h);
// - Evaluator: the FID's VAE, one encoder and one decoder, not conditioned;
// - Temporal: a style model of clips over time (model/temporal.h): a content code per few frames,
//   normalised over each clip, decoded with a style label into a change of the clip; trained on
//   every clip of every style and content.
// - StyleCode: a style model of clips with a style code taken from a clip (model/style_code.h):
//   content steps normalised over each clip, decoded with a code by AdaIN into a change of the
//   clip; trained on unpaired windows of every take with the full cycle.
enum class ModelKind { StyleVae, Evaluator, Temporal, StyleCode };
// The style VAE's training objective (docs/method.md):
// - Paper: the paper's reading. The mixed latent of a content and a style frame, decoded with
//   the style's emotion, reconstructs the content frame (weight mixed_weight).
// - Self: only the two self-reconstructions.
// - WeakPairs: as Paper, but where the content frame's content has a real take in the style's
//   emotion, the mixed latent reconstructs that take's frame aligned to it in time (DTW), with
//   weight 1; other content frames keep the Paper target with weight mixed_weight.
enum class Objective { Paper, Self, WeakPairs };
// What the window critic reads (ModelConfig::critic_input):
// - Frames: windows of frames, real takes in training and generated frames (content + change);
// - Change: windows of changes to a normal take, the weak pairs' (aligned take - normal take, a
//   zero change for normal) in training and the decoder's change: a style of changing a motion
//   that it can learn from some contents and ask of any other;
// - Velocities: windows of frames as Frames, each frame beside its velocity (the frame minus the
//   one before it in its window): how fast a pose changes, which the recognizers read and which
//   a critic of poses alone can miss;
// - Pairs: windows of pairs of frames, a normal take's beside the frame that stands for it: the
//   weak pairs' aligned take (labelled with its style) or the normal frame itself (normal) in
//   training, the generated frame in the model's term. It judges a frame as a version of the
//   motion it came from, so a change of content reads as wrong, whatever the style.
enum class CriticInput { Frames, Change, Velocities, Pairs };
// How the window critic learns (ModelConfig::critic_training):
// - Frozen: trained on the real takes before the model, then only passed through (it is fooled
//   within ten epochs: docs/method.md);
// - Adversarial: also trained beside the model, every step, to tell the generated windows (one
//   class more) from the real takes' styles, so that what fools it today does not tomorrow. Its
//   weights and Adam moments are then part of the training state, in the checkpoint.
enum class CriticTraining { Frozen, Adversarial };

struct ModelConfig {
  ModelKind kind = ModelKind::StyleVae;
  uint32_t features = 132;                   // 66 Euler angles as (cos, sin)
  uint32_t labels = 5;                       // one-hot styles (0 for the evaluator: no conditioning)
  // The labels of the one-hot conditioning in index order, the neutral style first (empty for
  // the evaluator). The trainer sets them from its data (run::TrainingData::styles).
  data::StyleNames styles = data::paper_styles();
  uint32_t latent = 3;
  std::vector<uint32_t> hidden = {216, 648, 216};
  float beta = 0.001f;                       // weight of the KL terms
  float alpha = 0.3f;                        // AdaIN blend in training (mixed objective)
  float adain_epsilon = 1e-5f;
  float learning_rate = 1e-4f;
  Objective objective = Objective::Paper;
  float mixed_weight = 1.0f;  // weight of the mixed term's content targets (Paper, WeakPairs)
  // Frames each encoder sees and the decoder reconstructs around a frame: W = 1 is the paper's
  // model of independent frames; W > 1 (odd) gives both a temporal context of W frames.
  uint32_t window = 1;
  // The decoder outputs a change to the frame it is given (the content frame, for the mixed
  // term) instead of a frame: generated = content + decoder(z, label, content). What stays the
  // same is then the default, and the emotion is what the decoder adds.
  bool residual = false;
  // Generation: a residual model's change is added this many times unless the caller says
  // otherwise (1 as trained; chosen with the model on held-out figures, docs/method.md).
  // Training never reads it, so models that differ only here train the same.
  float gain = 1.0f;
  // Weight mu of the window critic's term (0: none; model/critic.h, docs/method.md). A critic
  // of windows of frames is trained on the real takes the model may see and frozen; then each
  // step decodes windows of consecutive content frames with the batch's style and adds mu times
  // the critic's squared error against that style, which says "look like style e" to contents
  // that have no take in it, without saying "stay neutral". Residual decoder, mixed term, W = 1.
  float critic_weight = 0.0f;
  CriticInput critic_input = CriticInput::Frames;
  CriticTraining critic_training = CriticTraining::Frozen;
  // The temporal model's weights (model/temporal.h): of the cycle term (its own style back from
  // the stylised clip) and of the smoothness term (frame-to-frame change of the change it adds).
  float cycle_weight = 1.0f;
  float smooth_weight = 1.0f;
  // The style-code adversary's R1 weight gamma (model/style_code.h): the penalty on the critic's
  // input gradient at real windows. 10 is the pilot's written value and every checkpoint's before
  // the field; measured, it holds the critic at D = 0 (its hinge loss 1.98 all run long: no
  // signal), so the style-code default is lower (ModelConfig::style_code, docs/method.md).
  float penalty_gamma = 10.0f;
  // The style-code decoder's change to each feature is its convolutions' output times the
  // feature's scale: 0 where the feature never moves in the training data (Bandai-Namco-1's
  // joint_Root rotation, held at 0 by the capture), 1 elsewhere; the trainer sets them from its
  // data (run::conditioned_on); empty: every scale 1. A change where real clips never vary is
  // what a recognizer reads first; the style-code decoder, with no target for its stylised
  // clips, moved them 7-9 degrees. (Scales of each feature's spread were tried and held nothing:
  // the units below do that; docs/results.md, the style-code model's step 5.)
  std::vector<float> change_scales;
  // The style-code model reads and writes each feature in units of its spread over the training
  // frames: (x - feature_means) / feature_spreads (spreads floored at kFeatureSpreadFloor), so
  // that its terms weigh a feature's error against how far real clips move it (a knee's off-axis
  // rotation, spread 0.2-0.4 degrees, moved 4 degrees, is 10-20 spreads). Set from the data by
  // run::conditioned_on; empty: the features as they are.
  std::vector<float> feature_means, feature_spreads;
  static constexpr float kFeatureSpreadFloor = 0.01f;  // of a cosine or sine: about 0.6 degrees

  uint32_t window_width() const { return window * features; }  // the features of a window of frames
  uint32_t encoder_inputs() const { return window_width() + labels; }
  uint32_t decoder_inputs() const { return latent + labels + (residual ? window_width() : 0); }
  uint32_t decoder_outputs() const { return window_width(); }
  // Style models (conditioned on style labels, generating emotional versions of motions).
  bool is_stylizer() const { return kind != ModelKind::Evaluator; }
  bool has_mixed_term() const { return kind == ModelKind::StyleVae && objective != Objective::Self; }
  // The window critic (model/critic.h) of the style VAE and the temporal model.
  bool has_critic() const { return is_stylizer() && kind != ModelKind::StyleCode && critic_weight > 0; }
  // The style-code model's adversary (model/style_code.h), critic_weight its term's weight.
  bool has_style_adversary() const { return kind == ModelKind::StyleCode && critic_weight > 0; }
  bool has_adversary() const { return has_critic() && critic_training == CriticTraining::Adversarial; }
  bool critic_reads_frames() const { return critic_input != CriticInput::Change; }  // generated frames, real takes
  // Empty when the critic's weight fits the rest of the model; else what does not.
  std::string critic_problem() const;
  void set_styles(const data::StyleNames& names);  // and labels
  // The conditioning index of a style; throws std::invalid_argument naming it and the model's styles.
  uint32_t style_index(const std::string& name) const { return data::style_index(styles, name); }

  static ModelConfig evaluator();
  // The temporal model's defaults (model/temporal.h): latent = content channels per step, hidden
  // = {channels of the encoder and the decoder}, window = the frames its first layer reads.
  static ModelConfig temporal();
  // The style-code model's defaults (model/style_code.h): hidden = {channels of every network
  // and of the code}; the pilot's learning rate and weights (docs/emotion-measurements.md).
  static ModelConfig style_code();
  nlohmann::json to_json() const;
  static ModelConfig from_json(const nlohmann::json& json);  // throws naming the field
  // Empty when both describe the same network; else the first field that differs.
  std::string difference(const ModelConfig& other) const;
};

// Settings given on top of a variant (emovae train's flags, emovae.train's keywords); those left
// unset keep the variant's.
struct ModelOverrides {
  std::optional<std::string> objective;  // paper, self, weak-pairs
  std::optional<float> mixed_weight, learning_rate, beta, alpha, critic_weight, cycle_weight, smooth_weight,
      penalty_gamma;
  std::optional<uint32_t> window;
  std::optional<bool> residual;
  std::optional<std::string> critic_input;  // frames, change, velocities, pairs
  std::optional<std::string> critic_training;  // frozen, adversarial
  // Throws naming a value out of its range (NaN included): lr in (0, 1], beta and the weights in
  // [0, 100] (the smoothness term's in [0, 10^4]), the R1 weight in [0, 100], alpha in [0, 1].
  void check_ranges() const;
  // Throws as check_ranges, or naming a bad objective.
  ModelConfig applied_to(ModelConfig config) const;
};

std::string to_string(ModelKind kind);
ModelKind model_kind_from_string(const std::string& name);  // throws listing the names
std::string to_string(Objective objective);
Objective objective_from_string(const std::string& name);  // throws listing the names
std::string to_string(CriticInput input);
CriticInput critic_input_from_string(const std::string& name);  // throws listing the names
std::string to_string(CriticTraining training);
CriticTraining critic_training_from_string(const std::string& name);  // throws listing the names

}  // namespace emovae::model
