#pragma once
// A model checkpoint: weights, Adam moments, where training stands, and the model's
// configuration, in one safetensors file. Parameters keep their names ("decoder.fc0.weight");
// Adam's moments are "adam_m.NAME" and "adam_v.NAME"; an adversarial critic's are stored the same way
// ("critic.fc0.weight"), as it trains beside the model. The content/style encoders are stored
// stacked as "encoders.*" with the first index 0 = content, 1 = style.
#include <filesystem>
#include <memory>

#include "host/model/vae.h"

namespace emovae::run {

// Where a training run stands; saved with every checkpoint.
struct TrainingState {
  uint64_t step = 0;            // optimizer steps done
  uint32_t epoch = 0;           // epochs completed, plus...
  uint32_t batch_in_epoch = 0;  // ...batches done of the next one
  uint64_t seed = 0;
  uint32_t batch = 256;
  uint32_t total_epochs = 0;
  // The loss sums and pairs of the batches done in the current epoch, so that an epoch split by
  // an interruption reports the same means as one run straight through.
  std::vector<double> epoch_sums;
  uint64_t epoch_pairs = 0;
  std::string skeleton;  // Skeleton::signature() of the training motions
  // The training skeleton in a typical pose, one-frame BVH text (TrainingData::rig): what clips of
  // other skeletons are retargeted onto. Empty in checkpoints written before retargeting.
  std::string rig;
  // A style VAE's style statistics by label (run/style_statistics.h: labels x 2 x latent), what
  // generation takes for an emotion given without a style clip; stored as the tensor
  // "style_statistics". Empty in checkpoints written before them, and for the other kinds.
  std::vector<float> style_statistics;
  bool has_adam = true;
};

void save_checkpoint(const std::filesystem::path& path, const model::Model& model, const TrainingState& state);

// The configuration stored in a checkpoint, to build a matching model.
model::ModelConfig checkpoint_config(const std::filesystem::path& path);

// Loads weights (and Adam moments) into `model`; refuses a checkpoint of another kind, another
// configuration or other tensor shapes, saying which.
TrainingState load_checkpoint(const std::filesystem::path& path, model::Model& model);

// A model of the checkpoint's own configuration with its weights loaded, reading the file once.
struct LoadedModel {
  std::unique_ptr<model::Model> model;
  TrainingState state;
};
LoadedModel load_model(nn::Backend& backend, const std::filesystem::path& path);

}  // namespace emovae::run
