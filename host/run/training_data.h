#pragma once
// The frames a model trains on, as feature rows, and the batches of each epoch.
#include <cstdint>
#include <vector>

#include "host/model/config.h"
#include "host/motion/dataset.h"

namespace emovae::run {

struct FrameSet {
  std::vector<float> features;  // count x feature_count
  uint32_t count = 0;
  void append(const std::vector<float>& more, uint32_t rows);
};

struct TrainingData {
  uint32_t feature_count = 0;
  std::string skeleton;             // Skeleton::signature() of the motions (empty for synthetic data)
  FrameSet content;                 // every `normal` frame (the style VAE's content set)
  std::vector<FrameSet> emotions;   // by emotion index: the style set (indices 1..4)
  FrameSet all;                     // every frame of the data set (the evaluator)
};

// Loads the motions of the data set and turns them into feature rows. Throws if a motion has
// another skeleton than the first (the model's input layout is fixed).
TrainingData load_training_data(const motion::DatasetIndex& index);

// One training batch: `style_rows` index the emotion's frames (the evaluator: every frame),
// `content_rows` the content frames they are paired with.
struct Batch {
  uint32_t emotion = 0;
  std::vector<uint32_t> style_rows;
  std::vector<uint32_t> content_rows;
};

// The batches of epoch `epoch`, a pure function of (data sizes, batch size, seed, epoch), so a
// resumed run sees the same batches. Style VAE: each emotion's frames shuffled and cut into
// batches of one emotion (the last one partial), each style frame paired with a uniformly drawn
// normal frame; all batches then shuffled. Evaluator: all frames shuffled and cut.
std::vector<Batch> epoch_batches(const TrainingData& data, model::ModelKind kind, uint32_t batch, uint64_t seed,
                                 uint32_t epoch);

// Pairs (style frames) per epoch.
uint64_t pairs_per_epoch(const TrainingData& data, model::ModelKind kind);

}  // namespace emovae::run
