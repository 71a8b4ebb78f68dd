#include "host/run/style_statistics.h"

#include <cmath>

#include "host/model/generator.h"
#include "host/run/training_data.h"

namespace emovae::run {

std::vector<double> latent_statistics(const std::vector<float>& latents, uint32_t latent) {
  const size_t rows = latents.size() / latent;
  std::vector<double> stats(2 * latent, 0.0);
  for (uint32_t c = 0; c < latent; ++c) {
    double mean = 0, variance = 0;
    for (size_t r = 0; r < rows; ++r) mean += latents[r * latent + c];
    mean /= double(rows);
    for (size_t r = 0; r < rows; ++r) variance += (latents[r * latent + c] - mean) * (latents[r * latent + c] - mean);
    stats[c] = mean;
    stats[latent + c] = variance / double(rows);
  }
  return stats;
}

std::vector<float> rows_with_statistics(const float* mean, const float* variance, uint32_t latent) {
  std::vector<float> rows(2 * latent);
  for (uint32_t c = 0; c < latent; ++c) {
    const float deviation = std::sqrt(std::max(variance[c], 0.0f));
    rows[c] = mean[c] + deviation;
    rows[latent + c] = mean[c] - deviation;
  }
  return rows;
}

std::vector<float> style_statistics(model::Model& model, const TrainingData& data) {
  const model::ModelConfig& c = model.config();
  const uint32_t labels = uint32_t(c.styles.size()), latent = c.latent;
  // Every take in one of the model's styles, encoded in one pass with its own label.
  model::Clips clips;
  std::vector<uint32_t> frame_labels, clip_labels;
  for (const Clip& clip : data.clips) {
    const int label = data::style_position(c.styles, clip.style);
    if (label < 0 || clip.count == 0) continue;
    clips.features.insert(clips.features.end(), data.frames.begin() + size_t(clip.first) * c.features,
                          data.frames.begin() + size_t(clip.first + clip.count) * c.features);
    clips.frames.push_back(clip.count);
    frame_labels.resize(frame_labels.size() + clip.count, uint32_t(label));
    clip_labels.push_back(uint32_t(label));
  }
  std::vector<double> sums(size_t(labels) * 2 * latent, 0.0);
  std::vector<uint32_t> takes(labels, 0);
  if (!clip_labels.empty() && c.kind == model::ModelKind::StyleCode) {
    // A style-code model's: the mean and variance of its takes' codes.
    model::Generator generator(model);
    const std::vector<float> codes = generator.style_codes(clips);
    std::vector<std::vector<float>> by_label(labels);
    for (size_t k = 0; k < clip_labels.size(); ++k)
      by_label[clip_labels[k]].insert(by_label[clip_labels[k]].end(), codes.begin() + k * latent,
                                      codes.begin() + (k + 1) * latent);
    for (uint32_t l = 0; l < labels; ++l) {
      if (by_label[l].empty()) continue;
      const auto stats = latent_statistics(by_label[l], latent);
      for (size_t i = 0; i < stats.size(); ++i) sums[l * 2 * latent + i] = stats[i];
      takes[l] = 1;  // the statistics are already over the takes
    }
  } else if (!clip_labels.empty()) {
    model::Generator generator(model);
    const std::vector<float> z = generator.encode(clips, 1, frame_labels);
    size_t row = 0;
    for (size_t k = 0; k < clip_labels.size(); ++k) {
      const std::vector<float> rows(z.begin() + row * latent, z.begin() + (row + clips.frames[k]) * latent);
      row += clips.frames[k];
      const auto stats = latent_statistics(rows, latent);
      for (size_t i = 0; i < stats.size(); ++i) sums[clip_labels[k] * 2 * latent + i] += stats[i];
      ++takes[clip_labels[k]];
    }
  }
  std::vector<float> out(sums.size());
  for (uint32_t l = 0; l < labels; ++l)
    for (uint32_t i = 0; i < 2 * latent; ++i)
      out[l * 2 * latent + i] = takes[l] ? float(sums[l * 2 * latent + i] / takes[l]) : NAN;
  return out;
}

}  // namespace emovae::run
