#include "host/run/training_data.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "host/model/critic.h"
#include "host/model/style_code.h"
#include "host/model/temporal.h"
#include "host/motion/body.h"
#include "host/motion/features.h"
#include "host/run/seed_mix.h"
#include "host/run/weak_pairs.h"

namespace emovae::run {

void TrainingData::add_clip(const std::vector<float>& features, uint32_t count, const std::string& content_name,
                            const std::string& style) {
  const uint32_t first = frame_count();
  frames.insert(frames.end(), features.begin(), features.end());
  clips.push_back({first, count, content_name, style});
  clip_of.resize(first + count, uint32_t(clips.size() - 1));
  if (emotions.size() < styles.size()) emotions.resize(styles.size());
  const auto e = std::find(styles.begin(), styles.end(), style) - styles.begin();
  for (uint32_t row = first; row < first + count; ++row) {
    all.push_back(row);
    if (e == 0) content.push_back(row);
    else if (e < std::ptrdiff_t(styles.size())) emotions[e].push_back(row);
  }
}

namespace {

// The neutral frame nearest the mean of the neutral frames' features (a real pose, standing as
// most of the data does), on its clip's skeleton, as one-frame BVH text with the reference root
// (a first joint that is not the hips) at the origin.
std::string typical_pose(const TrainingData& data, const std::vector<motion::Motion>& motions,
                         const std::vector<size_t>& motion_of_clip) {
  const std::vector<uint32_t>& rows = data.content.empty() ? data.all : data.content;
  if (rows.empty()) return "";
  const size_t n = data.feature_count;
  std::vector<double> mean(n, 0.0);
  for (uint32_t row : rows)
    for (size_t k = 0; k < n; ++k) mean[k] += data.frames[size_t(row) * n + k];
  for (double& m : mean) m /= double(rows.size());
  uint32_t best = rows[0];
  double best_distance = -1;
  for (uint32_t row : rows) {
    double d = 0;
    for (size_t k = 0; k < n; ++k) {
      const double off = data.frames[size_t(row) * n + k] - mean[k];
      d += off * off;
    }
    if (best_distance < 0 || d < best_distance) best = row, best_distance = d;
  }
  const Clip& clip = data.clips[data.clip_of[best]];
  const motion::Motion& source = motions[motion_of_clip[data.clip_of[best]]];
  const double* frame = source.frame(best - clip.first);
  motion::Motion pose{source.skeleton, source.frame_time, 1, std::vector<double>(frame, frame + source.skeleton.channel_count())};
  const motion::Joint& root = pose.skeleton.joints[0];
  if (motion::body_layout(pose.skeleton).centre != 0)
    for (size_t c = 0; c < root.channels.size(); ++c) pose.values[root.first_channel + c] = 0.0;
  return motion::format_bvh(pose);
}

}  // namespace

TrainingData load_training_data(const motion::DatasetIndex& index, const DataOptions& options) {
  auto motions = motion::load_motions(index.motions);
  if (motions.empty()) throw std::runtime_error("the data set holds no motions");
  TrainingData data;
  data.styles = options.styles.empty() ? motion::choose_styles(index) : options.styles;
  data.emotions.resize(data.styles.size());
  const motion::Skeleton& reference = motions[0].skeleton;
  const motion::FeatureLayout layout = motion::feature_layout(reference);
  data.feature_count = static_cast<uint32_t>(layout.feature_count());
  data.skeleton = reference.signature();
  std::vector<size_t> motion_of_clip;  // by clip: its motion
  for (size_t i = 0; i < motions.size(); ++i) {
    if (!motions[i].skeleton.same_layout(reference))
      throw std::runtime_error(index.motions[i].bvh.string() + ": its skeleton differs from " +
                               index.motions[0].bvh.string() + "'s (joints or channels)");
    const auto& entry = index.motions[i];
    const bool styled = data::style_position(data.styles, entry.style) > 0;
    if (styled && std::count(options.hold_out.begin(), options.hold_out.end(), entry.content)) continue;
    data.add_clip(motion::motion_features(motions[i], layout), uint32_t(motions[i].frame_count), entry.content,
                  entry.style);
    motion_of_clip.push_back(i);
  }
  align_weak_pairs(data);
  data.rig = typical_pose(data, motions, motion_of_clip);
  return data;
}

model::ModelConfig conditioned_on(model::ModelConfig config, const TrainingData& data) {
  if (config.is_stylizer()) config.set_styles(data.styles);
  if (config.kind == model::ModelKind::StyleCode && data.frame_count() > 0) {
    const size_t F = data.feature_count, n = data.frame_count();
    config.feature_means.assign(F, 0.0f);
    config.feature_spreads.assign(F, model::ModelConfig::kFeatureSpreadFloor);
    config.change_scales.assign(F, 0.0f);  // 0 where a feature never moves, 1 elsewhere
    for (size_t f = 0; f < F; ++f) {
      double sum = 0;
      bool still = true;
      for (size_t r = 0; r < n; ++r) sum += data.frames[r * F + f], still = still && data.frames[r * F + f] == data.frames[f];
      const double mean = sum / double(n);
      double square = 0;  // about the mean: a cosine near 1 spreads by 1e-5
      for (size_t r = 0; r < n; ++r) square += (data.frames[r * F + f] - mean) * (data.frames[r * F + f] - mean);
      config.feature_means[f] = float(mean);
      config.feature_spreads[f] = std::max(float(std::sqrt(square / double(n))), model::ModelConfig::kFeatureSpreadFloor);
      config.change_scales[f] = still ? 0.0f : 1.0f;  // exactly, whatever the rounding of the sums
    }
  }
  return config;
}

namespace {

// The windows of `length` frames of an epoch: (take, first frame) of every take in the model's
// styles, every half window from `offset`, and those that start on its first frame and end on
// its last, so that every frame is in one; a take shorter than a window gives one from its start
// (its last frame repeated), or, without `short_takes`, none.
std::vector<std::pair<uint32_t, uint32_t>> take_windows(const TrainingData& data, uint32_t length, uint32_t offset,
                                                        bool short_takes) {
  const uint32_t hop = length / 2;
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (uint32_t k = 0; k < data.clips.size(); ++k) {
    const Clip& clip = data.clips[k];
    if (data::style_position(data.styles, clip.style) < 0 || (!short_takes && clip.count < length)) continue;
    const uint32_t last_start = clip.count > length ? clip.count - length : 0;
    if (offset > 0 && last_start > 0) out.push_back({k, 0});
    for (uint32_t start = offset; start < last_start; start += hop) out.push_back({k, start});
    out.push_back({k, last_start});
  }
  return out;
}

std::vector<Batch> temporal_batches(const TrainingData& data, uint32_t batch, std::mt19937_64& rng) {
  const uint32_t per_batch = std::max(1u, batch / model::kTemporalClip);
  if (data.styles.size() < 2) throw std::runtime_error("a temporal model needs a style besides " + data.styles[0]);
  auto clips = take_windows(data, model::kTemporalClip, uint32_t(rng() % (model::kTemporalClip / 2)), true);
  std::shuffle(clips.begin(), clips.end(), rng);
  std::vector<Batch> batches;
  for (size_t first = 0; first < clips.size(); first += per_batch) {
    Batch b;
    b.emotion = 1 + uint32_t(rng() % (data.styles.size() - 1));
    std::mt19937_64 pick(rng());
    for (size_t i = first; i < std::min(clips.size(), first + per_batch); ++i) {
      const auto [k, start] = clips[i];
      const Clip& clip = data.clips[k];
      const uint32_t own = uint32_t(data::style_position(data.styles, clip.style)), last = clip.first + clip.count - 1;
      b.clip_styles.push_back(own);
      for (uint32_t f = 0; f < model::kTemporalClip; ++f) {
        const uint32_t row = std::min(clip.first + start + f, last);
        b.style_rows.push_back(row);
        // The target in the batch's style: the aligned take (a normal clip's), the clip itself
        // (one already in that style), else none.
        const std::vector<uint32_t>* takes =
            own == 0 && b.emotion < data.aligned.size() && row < data.aligned[b.emotion].size() ? &data.aligned[b.emotion][row]
                                                                                              : nullptr;
        if (takes && !takes->empty()) {
          b.mixed_targets.push_back((*takes)[std::uniform_int_distribution<size_t>(0, takes->size() - 1)(pick)]);
          b.mixed_weights.push_back(1.0f);
        } else {
          b.mixed_targets.push_back(row);
          b.mixed_weights.push_back(own == b.emotion ? 1.0f : 0.0f);
        }
      }
    }
    batches.push_back(std::move(b));
  }
  return batches;
}

// The style-code model's: windows A of every take long enough (the pilot leaves shorter takes
// out: a repeated last frame would be a stillness to learn), shuffled and cut; each batch's
// windows B drawn uniformly from the same windows, unpaired.
std::vector<Batch> style_code_batches(const TrainingData& data, uint32_t batch, std::mt19937_64& rng) {
  constexpr uint32_t T = model::kStyleCodeClip;
  const uint32_t per_batch = std::max(1u, batch / T);
  if (data.styles.size() < 2) throw std::runtime_error("a style-code model needs a style besides " + data.styles[0]);
  auto windows = take_windows(data, T, uint32_t(rng() % (T / 2)), false);
  if (windows.empty())
    throw std::runtime_error("a style-code model trains on takes of at least " + std::to_string(T) +
                             " frames, and the data has none in its styles");
  std::shuffle(windows.begin(), windows.end(), rng);
  auto add = [&](Batch& b, std::vector<uint32_t>& rows, std::pair<uint32_t, uint32_t> window) {
    const Clip& clip = data.clips[window.first];
    b.clip_styles.push_back(uint32_t(data::style_position(data.styles, clip.style)));
    for (uint32_t f = 0; f < T; ++f) rows.push_back(clip.first + window.second + f);
  };
  std::vector<Batch> batches;
  for (size_t first = 0; first < windows.size(); first += per_batch) {
    Batch b;
    const size_t end = std::min(windows.size(), first + per_batch);
    for (size_t i = first; i < end; ++i) add(b, b.style_rows, windows[i]);
    for (size_t i = first; i < end; ++i) add(b, b.content_rows, windows[rng() % windows.size()]);
    batches.push_back(std::move(b));
  }
  return batches;
}

}  // namespace

std::vector<Batch> epoch_batches(const TrainingData& data, const model::ModelConfig& config, uint32_t batch,
                                 uint64_t seed, uint32_t epoch) {
  if (batch == 0) throw std::invalid_argument("the batch size must be at least 1");
  std::mt19937_64 rng(mix(seed ^ mix(epoch)));
  std::vector<Batch> batches;
  auto cut = [&](uint32_t emotion, const std::vector<uint32_t>& rows) {
    std::vector<uint32_t> order = rows;
    std::shuffle(order.begin(), order.end(), rng);
    for (size_t first = 0; first < order.size(); first += batch) {
      Batch b;
      b.emotion = emotion;
      b.style_rows.assign(order.begin() + first, order.begin() + std::min(order.size(), first + batch));
      batches.push_back(std::move(b));
    }
  };
  if (config.kind == model::ModelKind::Evaluator) {
    cut(0, data.all);
    return batches;
  }
  if (config.kind == model::ModelKind::Temporal) return temporal_batches(data, batch, rng);
  if (config.kind == model::ModelKind::StyleCode) return style_code_batches(data, batch, rng);
  if (data.content.empty())
    throw std::runtime_error("the data set has no " + (data.styles.empty() ? std::string("neutral") : data.styles[0]) +
                             " (content) frames");
  for (uint32_t e = 1; e < data.emotions.size(); ++e) cut(e, data.emotions[e]);
  std::shuffle(batches.begin(), batches.end(), rng);
  const bool weak = config.objective == model::Objective::WeakPairs;
  for (size_t i = 0; i < batches.size(); ++i) {
    Batch& b = batches[i];
    std::mt19937_64 pick(mix(seed ^ mix(epoch) ^ mix(i + 1)));
    std::uniform_int_distribution<size_t> content(0, data.content.size() - 1);
    // With a critic, the first whole windows' worth of content frames are runs of consecutive
    // frames of one clip (starting at a uniformly drawn frame, moved back to fit in its clip;
    // a clip shorter than a window repeats its last frame): decoded, they are the critic's windows.
    const size_t runs = config.has_critic() ? b.style_rows.size() / model::kCriticWindow : 0;
    for (size_t k = 0; k < runs; ++k) {
      const uint32_t row = data.content[content(pick)];
      const Clip& clip = data.clips[data.clip_of[row]];
      const uint32_t last = clip.first + clip.count - 1;
      const uint32_t start = std::max(clip.first, std::min(row, last + 1 - std::min(clip.count, model::kCriticWindow)));
      for (uint32_t i = 0; i < model::kCriticWindow; ++i) b.content_rows.push_back(std::min(start + i, last));
    }
    while (b.content_rows.size() < b.style_rows.size()) b.content_rows.push_back(data.content[content(pick)]);
    if (!config.has_mixed_term()) continue;
    for (uint32_t row : b.content_rows) {
      const std::vector<uint32_t>* takes =
          weak && b.emotion < data.aligned.size() && row < data.aligned[b.emotion].size() ? &data.aligned[b.emotion][row] : nullptr;
      if (takes && !takes->empty()) {  // a real take of this emotion, aligned: the target
        b.mixed_targets.push_back((*takes)[std::uniform_int_distribution<size_t>(0, takes->size() - 1)(pick)]);
        b.mixed_weights.push_back(1.0f);
      } else {
        b.mixed_targets.push_back(row);
        b.mixed_weights.push_back(config.mixed_weight);
      }
    }
  }
  return batches;
}

uint64_t pairs_per_epoch(const TrainingData& data, model::ModelKind kind) {
  if (kind == model::ModelKind::Evaluator) return data.all.size();
  if (kind == model::ModelKind::Temporal)  // at offset 0: an epoch's offset may give a clip more or less per take
    return uint64_t(take_windows(data, model::kTemporalClip, 0, true).size()) * model::kTemporalClip;
  if (kind == model::ModelKind::StyleCode)
    return uint64_t(take_windows(data, model::kStyleCodeClip, 0, false).size()) * model::kStyleCodeClip;
  uint64_t n = 0;
  for (size_t e = 1; e < data.emotions.size(); ++e) n += data.emotions[e].size();
  return n;
}

}  // namespace emovae::run
