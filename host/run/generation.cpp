#include "host/run/generation.h"

#include <map>
#include <stdexcept>

#include "host/motion/dataset.h"
#include "host/motion/features.h"

namespace emovae::run {

std::optional<uint32_t> emotion_from_name(const std::filesystem::path& path) {
  auto entry = motion::parse_motion_name(path);
  if (!entry) return std::nullopt;
  const auto& names = model::emotion_names();
  for (uint32_t i = 0; i < names.size(); ++i)
    if (names[i] == entry->style) return i;
  return std::nullopt;
}

namespace {

// Clips read once each, with their features.
struct ClipStore {
  std::map<std::filesystem::path, size_t> index;
  std::vector<std::filesystem::path> paths;
  std::vector<motion::Motion> motions;
  std::vector<std::vector<float>> features;

  size_t add(const std::filesystem::path& path) {
    auto [it, inserted] = index.emplace(path, paths.size());
    if (inserted) paths.push_back(path);
    return it->second;
  }
  void load(const model::ModelConfig& config, const std::string& skeleton) {
    std::vector<motion::MotionEntry> entries;
    for (const auto& p : paths) entries.push_back({p, "", "", ""});
    motions = motion::load_motions(entries);
    for (size_t i = 0; i < motions.size(); ++i) {
      const auto& m = motions[i];
      if (!skeleton.empty()) {
        std::string difference = m.skeleton.difference_from(skeleton);
        if (!difference.empty())
          throw std::runtime_error(paths[i].string() + ": another skeleton than the model was trained on: " + difference);
      }
      auto layout = motion::feature_layout(m.skeleton);
      if (layout.feature_count() != config.features)
        throw std::runtime_error(paths[i].string() + ": its skeleton gives " + std::to_string(layout.feature_count()) +
                                 " features per frame, the model takes " + std::to_string(config.features));
      if (m.frame_count == 0) throw std::runtime_error(paths[i].string() + ": the clip has no frames");
      features.push_back(motion::motion_features(m, layout));
    }
  }
};

}  // namespace

std::vector<motion::Motion> generate(model::Model& model, const std::vector<GenerationJob>& jobs,
                                     const GenerationSettings& settings) {
  const model::ModelConfig& c = model.config();
  if (c.kind != model::ModelKind::StyleVae)
    throw std::runtime_error("generation needs a style-transfer model; this is an " + model::to_string(c.kind) + " model");
  for (const auto& job : jobs) {
    if (!(job.alpha >= 0.0f && job.alpha <= 1.0f))
      throw std::invalid_argument("alpha must lie in [0, 1], got " + std::to_string(job.alpha));
    if (job.emotion >= c.labels) throw std::invalid_argument("emotion index " + std::to_string(job.emotion) + " is unknown");
  }
  const float gain = settings.gain.value_or(c.gain);
  if (gain != 1.0f && !c.residual)
    throw std::invalid_argument("a gain other than 1 needs a residual model (it scales the change the decoder adds)");
  // Content clips are encoded as `normal`; a style clip once per emotion it is used with.
  ClipStore clips;
  std::vector<size_t> content_clip(jobs.size()), style_clip(jobs.size());
  for (size_t j = 0; j < jobs.size(); ++j) {
    content_clip[j] = clips.add(jobs[j].content);
    style_clip[j] = clips.add(jobs[j].style);
  }
  clips.load(c, settings.skeleton);

  model::Generator generator(model);
  std::map<size_t, uint32_t> content_at;                    // clip -> first row in the content latents
  std::map<std::pair<size_t, uint32_t>, uint32_t> style_at;  // (clip, emotion) -> first row
  model::Clips content_clips, style_clips;
  std::vector<uint32_t> content_labels, style_labels;
  for (size_t j = 0; j < jobs.size(); ++j) {
    if (!content_at.count(content_clip[j])) {
      content_at[content_clip[j]] = uint32_t(content_labels.size());
      const auto& f = clips.features[content_clip[j]];
      content_clips.features.insert(content_clips.features.end(), f.begin(), f.end());
      content_labels.resize(content_labels.size() + clips.motions[content_clip[j]].frame_count, 0);
      content_clips.frames.push_back(uint32_t(clips.motions[content_clip[j]].frame_count));
    }
    auto key = std::make_pair(style_clip[j], jobs[j].emotion);
    if (!style_at.count(key)) {
      style_at[key] = uint32_t(style_labels.size());
      const auto& f = clips.features[style_clip[j]];
      style_clips.features.insert(style_clips.features.end(), f.begin(), f.end());
      style_labels.resize(style_labels.size() + clips.motions[style_clip[j]].frame_count, jobs[j].emotion);
      style_clips.frames.push_back(uint32_t(clips.motions[style_clip[j]].frame_count));
    }
  }
  auto content_latents = generator.encode(content_clips, 0, content_labels, settings.sample, settings.seed);
  auto style_latents = generator.encode(style_clips, 1, style_labels, settings.sample, settings.seed + 1);

  std::vector<model::LatentPair> pairs;
  std::vector<uint32_t> decoder_labels, content_rows;  // per output frame: its label, its content frame
  for (size_t j = 0; j < jobs.size(); ++j) {
    const uint32_t content_frames = uint32_t(clips.motions[content_clip[j]].frame_count);
    pairs.push_back({content_at[content_clip[j]], content_frames, style_at[{style_clip[j], jobs[j].emotion}],
                     uint32_t(clips.motions[style_clip[j]].frame_count), jobs[j].alpha});
    decoder_labels.resize(decoder_labels.size() + content_frames, jobs[j].emotion);
    for (uint32_t f = 0; f < content_frames; ++f) content_rows.push_back(content_at[content_clip[j]] + f);
  }
  auto mixed = generator.mix(content_latents, style_latents, pairs);
  auto decoded = generator.decode(mixed, decoder_labels, &content_clips, &content_rows, gain);

  std::vector<motion::Motion> out;
  size_t row = 0;
  for (size_t j = 0; j < jobs.size(); ++j) {
    const motion::Motion& content = clips.motions[content_clip[j]];
    auto layout = motion::feature_layout(content.skeleton);
    std::vector<float> features(decoded.begin() + row * c.features,
                                decoded.begin() + (row + content.frame_count) * c.features);
    row += content.frame_count;
    out.push_back(motion::motion_from_features(features, content.frame_count, content, layout));
    if (!jobs[j].out.empty()) motion::write_bvh(out.back(), jobs[j].out);
  }
  return out;
}

}  // namespace emovae::run
