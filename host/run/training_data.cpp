#include "host/run/training_data.h"

#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>

#include "host/motion/features.h"

namespace emovae::run {

void FrameSet::append(const std::vector<float>& more, uint32_t rows) {
  features.insert(features.end(), more.begin(), more.end());
  count += rows;
}

TrainingData load_training_data(const motion::DatasetIndex& index) {
  auto motions = motion::load_motions(index.motions);
  if (motions.empty()) throw std::runtime_error("the data set holds no motions");
  TrainingData data;
  data.emotions.resize(model::emotion_names().size());
  const motion::Skeleton& reference = motions[0].skeleton;
  const motion::FeatureLayout layout = motion::feature_layout(reference);
  data.feature_count = static_cast<uint32_t>(layout.feature_count());
  data.skeleton = reference.signature();
  for (size_t i = 0; i < motions.size(); ++i) {
    if (!motions[i].skeleton.same_layout(reference))
      throw std::runtime_error(index.motions[i].bvh.string() + ": its skeleton differs from " +
                               index.motions[0].bvh.string() + "'s (joints or channels)");
    auto features = motion::motion_features(motions[i], layout);
    const uint32_t rows = static_cast<uint32_t>(motions[i].frame_count);
    data.all.append(features, rows);
    const auto& names = model::emotion_names();
    auto e = std::find(names.begin(), names.end(), index.motions[i].style);
    if (e == names.begin()) data.content.append(features, rows);
    else if (e != names.end()) data.emotions[e - names.begin()].append(features, rows);
  }
  return data;
}

namespace {
// SplitMix64: derives independent generator seeds from (seed, epoch, batch).
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace

std::vector<Batch> epoch_batches(const TrainingData& data, model::ModelKind kind, uint32_t batch, uint64_t seed,
                                 uint32_t epoch) {
  if (batch == 0) throw std::invalid_argument("the batch size must be at least 1");
  std::mt19937_64 rng(mix(seed ^ mix(epoch)));
  std::vector<Batch> batches;
  auto cut = [&](uint32_t emotion, uint32_t count) {
    std::vector<uint32_t> order(count);
    std::iota(order.begin(), order.end(), 0u);
    std::shuffle(order.begin(), order.end(), rng);
    for (uint32_t first = 0; first < count; first += batch) {
      Batch b;
      b.emotion = emotion;
      b.style_rows.assign(order.begin() + first, order.begin() + std::min(count, first + batch));
      batches.push_back(std::move(b));
    }
  };
  if (kind == model::ModelKind::Evaluator) {
    cut(0, data.all.count);
  } else {
    if (data.content.count == 0) throw std::runtime_error("the data set has no normal (content) frames");
    for (uint32_t e = 1; e < data.emotions.size(); ++e) cut(e, data.emotions[e].count);
    std::shuffle(batches.begin(), batches.end(), rng);
    for (size_t i = 0; i < batches.size(); ++i) {
      std::mt19937_64 pick(mix(seed ^ mix(epoch) ^ mix(i + 1)));
      std::uniform_int_distribution<uint32_t> content(0, data.content.count - 1);
      for (size_t r = 0; r < batches[i].style_rows.size(); ++r) batches[i].content_rows.push_back(content(pick));
    }
  }
  return batches;
}

uint64_t pairs_per_epoch(const TrainingData& data, model::ModelKind kind) {
  if (kind == model::ModelKind::Evaluator) return data.all.count;
  uint64_t n = 0;
  for (size_t e = 1; e < data.emotions.size(); ++e) n += data.emotions[e].count;
  return n;
}

}  // namespace emovae::run
