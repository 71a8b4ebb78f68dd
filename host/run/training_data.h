#pragma once
// The frames a model trains on, as feature rows of one table (uploaded to the device once), the
// sets of rows each model draws from, and the batches of each epoch.
#include <cstdint>
#include <string>
#include <vector>

#include "host/model/config.h"
#include "host/motion/dataset.h"

namespace emovae::run {

// One clip: rows [first, first + count) of TrainingData::frames.
struct Clip {
  uint32_t first = 0, count = 0;
  std::string content, style;
};

struct TrainingData {
  // The labels the data's clips are filed under, the neutral style first (data/styles.h): the
  // style VAE trained on it is conditioned on them.
  data::StyleNames styles = data::paper_styles();
  uint32_t feature_count = 0;
  std::string skeleton;                         // Skeleton::signature() of the motions (empty for synthetic data)
  // The skeleton with its offsets in one typical pose of the data, as BVH text (empty for synthetic
  // data): how clips of other skeletons are retargeted onto the model's (motion/retarget.h).
  std::string rig;
  std::vector<float> frames;                    // every frame, clip after clip: frame_count() x feature_count
  std::vector<Clip> clips;
  std::vector<uint32_t> clip_of;                // by frame row: its clip
  std::vector<uint32_t> content;                // rows of the neutral clips: the style VAE's content set
  std::vector<std::vector<uint32_t>> emotions;  // by style index (1..): rows of that style's clips, its style set
  std::vector<uint32_t> all;                    // every row: the evaluator's set
  // Weak pairs (WeakPairs objective): aligned[e][row] lists, for a normal row whose content has
  // real takes in style e, the row of each such take aligned with it in time (run/weak_pairs).
  std::vector<std::vector<std::vector<uint32_t>>> aligned;

  uint32_t frame_count() const { return feature_count ? uint32_t(frames.size() / feature_count) : 0; }
  // Appends a clip of `count` feature rows and files its rows under its style's set: the content
  // set for the neutral style, the style set of one of the others, the evaluator's for all.
  void add_clip(const std::vector<float>& features, uint32_t count, const std::string& content, const std::string& style);
};

struct DataOptions {
  // The labels to file clips under (motion::choose_styles); empty: the data set's default.
  data::StyleNames styles;
  // Contents whose styled takes are left out (held-out protocol): their neutral takes stay,
  // their takes in the other styles are neither style frames nor weak-pair targets.
  std::vector<std::string> hold_out;
};

// Loads the motions of the data set and turns them into feature rows. Throws if a motion has
// another skeleton than the first (the model's input layout is fixed).
TrainingData load_training_data(const motion::DatasetIndex& index, const DataOptions& options = {});

// `config` conditioned on the data's styles (a style VAE; the evaluator is not conditioned), and
// a style-code model given each feature's mean and spread over the data's frames, the units it
// reads them in (ModelConfig::feature_spreads), and change scale 0 at the features that never
// move, 1 elsewhere (ModelConfig::change_scales).
model::ModelConfig conditioned_on(model::ModelConfig config, const TrainingData& data);

// One training batch: `style_rows` are frames of one emotion (the evaluator: any frames), paired
// with the `content_rows`. For the mixed term, `mixed_targets` are the rows the mixed latents
// reconstruct, with `mixed_weights` (empty without a mixed term).
// Temporal model: `style_rows` are the rows of clips of kTemporalClip frames (of every content
// and style), `clip_styles` each clip's style index, `emotion` the style they are given.
// Style-code model: `style_rows` are the rows of windows A, `content_rows` of as many windows B
// (kStyleCodeClip frames each, unpaired), `clip_styles` the styles of A's windows, then B's.
struct Batch {
  uint32_t emotion = 0;
  std::vector<uint32_t> clip_styles;
  std::vector<uint32_t> style_rows;
  std::vector<uint32_t> content_rows;
  std::vector<uint32_t> mixed_targets;
  std::vector<float> mixed_weights;
};

// The batches of epoch `epoch`, a pure function of (data, config, batch size, seed, epoch), so
// a resumed run sees the same batches. Style VAE: each emotion's frames shuffled and cut into
// batches of one emotion (the last one partial), each style frame paired with a uniformly drawn
// normal frame (with a critic, the first frames in runs of consecutive frames: its windows);
// all batches then shuffled. Evaluator: all frames shuffled and cut. Temporal: clips every half
// clip from an offset drawn per epoch, of every take in the model's styles, shuffled and cut,
// each batch given a style drawn uniformly among the non-neutral ones. Style code: windows every
// half window of every take at least a window long, shuffled and cut, each batch's windows B
// drawn uniformly from them.
std::vector<Batch> epoch_batches(const TrainingData& data, const model::ModelConfig& config, uint32_t batch,
                                 uint64_t seed, uint32_t epoch);

// Pairs (style frames; the temporal model: frames of its clips) per epoch.
uint64_t pairs_per_epoch(const TrainingData& data, model::ModelKind kind);

}  // namespace emovae::run
