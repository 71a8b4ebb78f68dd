#include "host/run/generation.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "host/motion/dataset.h"
#include "host/motion/features.h"

namespace emovae::run {

std::optional<uint32_t> style_from_name(const std::filesystem::path& path, const data::StyleNames& styles) {
  auto entry = motion::parse_motion_name(path);
  if (!entry) return std::nullopt;
  const int at = data::style_position(styles, entry->style);
  if (at < 0) return std::nullopt;
  return uint32_t(at);
}

namespace {

// The features of clips, checked against the model: its skeleton, its feature count, frames.
std::vector<std::vector<float>> clip_features(const std::vector<motion::Motion>& motions, const std::vector<std::string>& names,
                                              const model::ModelConfig& config, const std::string& skeleton) {
  std::vector<std::vector<float>> features;
  for (size_t i = 0; i < motions.size(); ++i) {
    const auto& m = motions[i];
    const std::string& name = names[i];
    if (!skeleton.empty()) {
      std::string difference = m.skeleton.difference_from(skeleton);
      if (!difference.empty()) throw std::runtime_error(name + ": another skeleton than the model was trained on: " + difference);
    }
    auto layout = motion::feature_layout(m.skeleton);
    if (layout.feature_count() != config.features)
      throw std::runtime_error(name + ": its skeleton gives " + std::to_string(layout.feature_count()) +
                               " features per frame, the model takes " + std::to_string(config.features));
    if (m.frame_count == 0) throw std::runtime_error(name + ": the clip has no frames");
    features.push_back(motion::motion_features(m, layout));
  }
  return features;
}

}  // namespace

std::vector<motion::Motion> generate(model::Model& model, const std::vector<motion::Motion>& clips,
                                     const std::vector<std::string>& names, const std::vector<ClipPair>& jobs,
                                     const GenerationSettings& settings) {
  const model::ModelConfig& c = model.config();
  if (c.kind != model::ModelKind::StyleVae)
    throw std::runtime_error("generation needs a style-transfer model; this is an " + model::to_string(c.kind) + " model");
  if (names.size() != clips.size()) throw std::invalid_argument("generate: one name per clip");
  for (const auto& job : jobs) {
    if (!(job.alpha >= 0.0f && job.alpha <= 1.0f))
      throw std::invalid_argument("alpha must lie in [0, 1], got " + std::to_string(job.alpha));
    if (job.emotion >= c.labels)
      throw std::invalid_argument("style index " + std::to_string(job.emotion) + " is not one of the model's " +
                                  std::to_string(c.labels) + " labels");
    if (job.content >= clips.size() || job.style >= clips.size())
      throw std::invalid_argument("generate: a pair names clip " + std::to_string(std::max(job.content, job.style)) +
                                  " of " + std::to_string(clips.size()));
  }
  const float gain = settings.gain.value_or(c.gain);
  if (gain != 1.0f && !c.residual)
    throw std::invalid_argument("a gain other than 1 needs a residual model (it scales the change the decoder adds)");
  const auto features = clip_features(clips, names, c, settings.skeleton);

  // Content clips are encoded as `normal`; a style clip once per emotion it is used with.
  model::Generator generator(model);
  std::map<size_t, uint32_t> content_at;                    // clip -> first row in the content latents
  std::map<std::pair<size_t, uint32_t>, uint32_t> style_at;  // (clip, emotion) -> first row
  model::Clips content_clips, style_clips;
  std::vector<uint32_t> content_labels, style_labels;
  for (const ClipPair& job : jobs) {
    if (!content_at.count(job.content)) {
      content_at[job.content] = uint32_t(content_labels.size());
      const auto& f = features[job.content];
      content_clips.features.insert(content_clips.features.end(), f.begin(), f.end());
      content_labels.resize(content_labels.size() + clips[job.content].frame_count, 0);
      content_clips.frames.push_back(uint32_t(clips[job.content].frame_count));
    }
    auto key = std::make_pair(job.style, job.emotion);
    if (!style_at.count(key)) {
      style_at[key] = uint32_t(style_labels.size());
      const auto& f = features[job.style];
      style_clips.features.insert(style_clips.features.end(), f.begin(), f.end());
      style_labels.resize(style_labels.size() + clips[job.style].frame_count, job.emotion);
      style_clips.frames.push_back(uint32_t(clips[job.style].frame_count));
    }
  }
  auto content_latents = generator.encode(content_clips, 0, content_labels, settings.sample, settings.seed);
  auto style_latents = generator.encode(style_clips, 1, style_labels, settings.sample, settings.seed + 1);

  std::vector<model::LatentPair> pairs;
  std::vector<uint32_t> decoder_labels, content_rows;  // per output frame: its label, its content frame
  for (const ClipPair& job : jobs) {
    const uint32_t content_frames = uint32_t(clips[job.content].frame_count);
    pairs.push_back({content_at[job.content], content_frames, style_at[{job.style, job.emotion}],
                     uint32_t(clips[job.style].frame_count), job.alpha});
    decoder_labels.resize(decoder_labels.size() + content_frames, job.emotion);
    for (uint32_t f = 0; f < content_frames; ++f) content_rows.push_back(content_at[job.content] + f);
  }
  auto mixed = generator.mix(content_latents, style_latents, pairs);
  auto decoded = generator.decode(mixed, decoder_labels, &content_clips, &content_rows, gain);

  std::vector<motion::Motion> out;
  size_t row = 0;
  for (const ClipPair& job : jobs) {
    const motion::Motion& content = clips[job.content];
    auto layout = motion::feature_layout(content.skeleton);
    std::vector<float> frames(decoded.begin() + row * c.features, decoded.begin() + (row + content.frame_count) * c.features);
    row += content.frame_count;
    out.push_back(motion::motion_from_features(frames, content.frame_count, content, layout));
  }
  return out;
}

std::vector<motion::Motion> generate(model::Model& model, const std::vector<GenerationJob>& jobs,
                                     const GenerationSettings& settings) {
  // Each file read once, in parallel.
  std::map<std::filesystem::path, size_t> index;
  std::vector<motion::MotionEntry> entries;
  std::vector<std::string> names;
  std::vector<ClipPair> pairs;
  auto add = [&](const std::filesystem::path& path) {
    auto [it, inserted] = index.emplace(path, entries.size());
    if (inserted) {
      entries.push_back({path, "", "", ""});
      names.push_back(path.string());
    }
    return it->second;
  };
  for (const auto& job : jobs) pairs.push_back({add(job.content), add(job.style), job.emotion, job.alpha});
  auto out = generate(model, motion::load_motions(entries), names, pairs, settings);
  for (size_t j = 0; j < jobs.size(); ++j)
    if (!jobs[j].out.empty()) motion::write_bvh(out[j], jobs[j].out);
  return out;
}

}  // namespace emovae::run
