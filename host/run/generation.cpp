#include "host/run/generation.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <stdexcept>

#include "host/motion/dataset.h"
#include "host/motion/features.h"
#include "host/motion/foot_contact.h"
#include "host/motion/retarget.h"
#include "host/run/emotion_track.h"
#include "host/run/style_statistics.h"

namespace emovae::run {

GenerationSettings evaluation_settings(const std::string& skeleton, const GenerationChoice& choice) {
  GenerationSettings s{false, 1, skeleton, choice.gain};
  s.foot_contact = choice.foot_contact;
  return s;
}

std::optional<uint32_t> style_from_name(const std::filesystem::path& path, const data::StyleNames& styles) {
  auto entry = motion::parse_motion_name(path);
  if (!entry) return std::nullopt;
  const int at = data::style_position(styles, entry->style);
  if (at < 0) return std::nullopt;
  return uint32_t(at);
}

namespace {

// The clips as the model takes them: on its skeleton, retargeted there where they are on
// another (with the way back for content clips).
struct ModelClips {
  std::vector<const motion::Motion*> clips;
  std::deque<motion::Motion> retargeted;
  std::vector<std::optional<motion::Retargeting>> back;  // by clip: onto its own skeleton again
  std::vector<std::optional<motion::JointMap>> maps;     // by clip: its own joint map, where it was retargeted
};

ModelClips on_model_skeleton(const std::vector<motion::Motion>& motions, const std::vector<std::string>& names,
                             const GenerationSettings& settings) {
  ModelClips out;
  out.back.resize(motions.size());
  out.maps.resize(motions.size());
  std::optional<motion::RigPose> rig;
  for (size_t i = 0; i < motions.size(); ++i) {
    const motion::Motion& m = motions[i];
    const std::string difference = settings.skeleton.empty() ? "" : m.skeleton.difference_from(settings.skeleton);
    if (difference.empty()) {
      out.clips.push_back(&m);
      continue;
    }
    if (settings.rig.empty())
      throw std::runtime_error(names[i] + ": another skeleton than the model was trained on: " + difference +
                               "; this checkpoint stores no pose of its skeleton to retarget onto (it was written "
                               "before retargeting): train it again to take clips of other skeletons");
    if (!rig) {
      motion::Motion pose = motion::parse_bvh(settings.rig, "the checkpoint's rig");
      motion::JointMap map = motion::find_joint_map(pose.skeleton, "the model's skeleton");
      rig = motion::RigPose{std::move(pose), std::move(map)};
    }
    if (m.frame_count == 0) throw std::runtime_error(names[i] + ": the clip has no frames");
    motion::JointMap map = settings.joint_map.empty()
                               ? motion::find_joint_map(m.skeleton, names[i])
                               : motion::read_joint_map(settings.joint_map, rig->pose.skeleton, rig->map, m.skeleton);
    if (settings.tell)
      settings.tell(names[i] + ": retargeted onto the model's skeleton by its " +
                    motion::describe_joint_map(map, m.skeleton, rig->map, rig->pose.skeleton));
    out.maps[i] = map;
    try {
      const motion::RigPose own = motion::reference_pose(m, std::move(map));
      out.retargeted.push_back(motion::Retargeting(own, *rig).apply(m));
      out.back[i].emplace(*rig, own);
    } catch (const std::invalid_argument& e) {  // a skeleton it cannot retarget: say whose
      throw std::runtime_error(names[i] + ": " + e.what());
    }
    out.clips.push_back(&out.retargeted.back());
  }
  return out;
}

// The features of clips on the model's skeleton, checked against the model: feature count, frames.
std::vector<std::vector<float>> clip_features(const std::vector<const motion::Motion*>& motions,
                                              const std::vector<std::string>& names, const model::ModelConfig& config) {
  std::vector<std::vector<float>> features;
  for (size_t i = 0; i < motions.size(); ++i) {
    const auto& m = *motions[i];
    const std::string& name = names[i];
    auto layout = motion::feature_layout(m.skeleton);
    if (layout.feature_count() != config.features)
      throw std::runtime_error(name + ": its skeleton gives " + std::to_string(layout.feature_count()) +
                               " features per frame, the model takes " + std::to_string(config.features));
    if (m.frame_count == 0) throw std::runtime_error(name + ": the clip has no frames");
    features.push_back(motion::motion_features(m, layout));
  }
  return features;
}

// A job's conditioning as generation blends it: its sources (a style clip or the stored
// statistics of an emotion, a label, a gain) and each content frame's weight of each (frames x
// sources). One emotion is one source of weight 1 at every frame, so that it goes the way of a
// track with one key and gives the same bytes.
struct Blend {
  std::vector<StyleKey<size_t>> sources;
  std::vector<float> weights;
};

Blend blend_of(const ClipPair& job, size_t frames, double frame_time, uint32_t styles) {
  Blend blend;
  if (!job.style_weights.empty()) {
    for (uint32_t k = 0; k < styles; ++k) blend.sources.push_back({0.0, kNoStyleClip, k, std::nullopt});
    blend.weights = job.style_weights;
  } else if (!job.track.empty()) {
    blend.sources = job.track;
    std::vector<double> seconds;
    for (const auto& key : job.track) seconds.push_back(key.seconds);
    blend.weights = key_weights(seconds, frames, frame_time);
  } else {
    blend.sources = {{0.0, job.style, job.emotion, std::nullopt}};
    blend.weights.assign(frames, 1.0f);
  }
  // A source no frame takes is left out: a style the weights never use needs no statistics.
  const size_t n = blend.sources.size();
  Blend used;
  std::vector<size_t> kept;
  for (size_t s = 0; s < n; ++s)
    for (size_t f = 0; f < frames; ++f)
      if (blend.weights[f * n + s] != 0.0f) {
        kept.push_back(s);
        used.sources.push_back(blend.sources[s]);
        break;
      }
  for (size_t f = 0; f < frames; ++f)
    for (size_t s : kept) used.weights.push_back(blend.weights[f * n + s]);
  return used;
}

// The gain of a source's change: none for the neutral style on a residual model (a key of it is
// the content as it is), else its intensity, else the call's gain.
float source_gain(const StyleKey<size_t>& source, const model::ModelConfig& c, float gain) {
  if (c.residual && source.emotion == 0) return 0.0f;
  return source.intensity.value_or(gain);
}

// Per output frame, back to back over the jobs: the label weights (frames x labels) and the gain
// of the blended conditioning.
struct FrameConditioning {
  std::vector<float> label_weights, gains;
};
FrameConditioning frame_conditioning(const std::vector<Blend>& blends, const model::ModelConfig& c, float gain) {
  FrameConditioning out;
  for (const Blend& blend : blends) {
    const size_t n = blend.sources.size(), frames = blend.weights.size() / n;
    for (size_t f = 0; f < frames; ++f) {
      out.label_weights.resize(out.label_weights.size() + c.labels, 0.0f);
      float* labels = out.label_weights.data() + out.label_weights.size() - c.labels;
      float g = 0.0f;
      for (size_t s = 0; s < n; ++s) {
        const float w = blend.weights[f * n + s];
        if (w == 0.0f) continue;
        labels[blend.sources[s].emotion] += w;
        g += w * source_gain(blend.sources[s], c, gain);
      }
      out.gains.push_back(g);
    }
  }
  return out;
}

// The style VAE's frames of every job, back to back: content clips encoded as `normal`, a style
// clip once per emotion it is used with (a source without one: the model's stored statistics of
// its emotion), one AdaIN per job and source, each frame's mixed latents the sources' weighted
// sum, then the decoder. AdaIN is linear in the style's mean and deviation, so the weighted sum
// of a frame's mixed latents is its latents mixed with the weighted mean and deviation: what is
// blended is the conditioning, before the decoder, not finished clips.
std::vector<float> style_vae_frames(model::Generator& generator, const std::vector<const motion::Motion*>& clips,
                                    const std::vector<std::vector<float>>& features, const std::vector<ClipPair>& jobs,
                                    const std::vector<Blend>& blends, const GenerationSettings& settings,
                                    const model::ModelConfig& c, float gain) {
  const uint32_t latent = c.latent;
  std::map<size_t, uint32_t> content_at;                    // clip -> first row in the content latents
  std::map<std::pair<size_t, uint32_t>, std::pair<uint32_t, uint32_t>> style_at;  // (clip, emotion) -> (first row, rows)
  model::Clips content_clips, style_clips;
  std::vector<uint32_t> content_labels, style_labels;
  for (size_t j = 0; j < jobs.size(); ++j) {
    const ClipPair& job = jobs[j];
    if (!content_at.count(job.content)) {
      content_at[job.content] = uint32_t(content_labels.size());
      const auto& f = features[job.content];
      content_clips.features.insert(content_clips.features.end(), f.begin(), f.end());
      content_labels.resize(content_labels.size() + clips[job.content]->frame_count, 0);
      content_clips.frames.push_back(uint32_t(clips[job.content]->frame_count));
    }
    for (const auto& source : blends[j].sources) {
      auto key = std::make_pair(source.style, source.emotion);
      if (source.style == kNoStyleClip || style_at.count(key)) continue;
      style_at[key] = {uint32_t(style_labels.size()), uint32_t(clips[source.style]->frame_count)};
      const auto& f = features[source.style];
      style_clips.features.insert(style_clips.features.end(), f.begin(), f.end());
      style_labels.resize(style_labels.size() + clips[source.style]->frame_count, source.emotion);
      style_clips.frames.push_back(uint32_t(clips[source.style]->frame_count));
    }
  }
  auto content_latents = generator.encode(content_clips, 0, content_labels, settings.sample, settings.seed);
  auto style_latents = style_labels.empty() ? std::vector<float>()
                                            : generator.encode(style_clips, 1, style_labels, settings.sample, settings.seed + 1);
  // An emotion without a style clip: two rows with the stored statistics of its style after the
  // clips' latents (AdaIN over them takes exactly those).
  for (const Blend& blend : blends)
    for (const auto& source : blend.sources) {
      auto key = std::make_pair(source.style, source.emotion);
      if (source.style != kNoStyleClip || style_at.count(key)) continue;
      style_at[key] = {uint32_t(style_latents.size() / latent), 2};
      const float* stats = settings.style_statistics.data() + size_t(source.emotion) * 2 * latent;
      const auto rows = rows_with_statistics(stats, stats + latent, latent);
      style_latents.insert(style_latents.end(), rows.begin(), rows.end());
    }

  std::vector<model::LatentPair> pairs;
  std::vector<uint32_t> content_rows;  // per output frame: its content frame
  for (size_t j = 0; j < jobs.size(); ++j) {
    const ClipPair& job = jobs[j];
    const uint32_t content_frames = uint32_t(clips[job.content]->frame_count);
    for (const auto& source : blends[j].sources) {
      const auto [first, rows] = style_at[{source.style, source.emotion}];
      pairs.push_back({content_at[job.content], content_frames, first, rows, job.alpha});
    }
    for (uint32_t f = 0; f < content_frames; ++f) content_rows.push_back(content_at[job.content] + f);
  }
  const auto mixed = generator.mix(content_latents, style_latents, pairs);
  // Each frame's latents: its sources' mixed latents, weighted (one source: weight 1, as they are).
  std::vector<float> blended(content_rows.size() * latent, 0.0f);
  size_t pair_row = 0, row = 0;
  for (size_t j = 0; j < jobs.size(); ++j) {
    const size_t n = blends[j].sources.size(), frames = clips[jobs[j].content]->frame_count;
    for (size_t f = 0; f < frames; ++f, ++row)
      for (size_t s = 0; s < n; ++s) {
        const float w = blends[j].weights[f * n + s];
        if (w == 0.0f) continue;
        const float* from = mixed.data() + (pair_row + s * frames + f) * latent;
        for (uint32_t k = 0; k < latent; ++k) blended[row * latent + k] += w * from[k];
      }
    pair_row += n * frames;
  }
  const FrameConditioning conditioning = frame_conditioning(blends, c, gain);
  return generator.decode(blended, conditioning.label_weights, &content_clips, &content_rows, conditioning.gains);
}

// The temporal model's: each job's content clip, each frame conditioned on its sources' labels
// and gains, weighted (the style clips are not read: a label is enough).
std::vector<float> temporal_frames(model::Generator& generator, const std::vector<const motion::Motion*>& clips,
                                   const std::vector<std::vector<float>>& features, const std::vector<ClipPair>& jobs,
                                   const std::vector<Blend>& blends, const model::ModelConfig& c, float gain) {
  model::Clips content;
  for (const ClipPair& job : jobs) {
    content.features.insert(content.features.end(), features[job.content].begin(), features[job.content].end());
    content.frames.push_back(uint32_t(clips[job.content]->frame_count));
  }
  const FrameConditioning conditioning = frame_conditioning(blends, c, gain);
  return generator.stylize(content, conditioning.label_weights, conditioning.gains);
}

// The style-code model's: each job's content clip, each frame given the blend of its sources'
// codes (a style clip's own, or its emotion's mean code among the stored statistics) and gains.
std::vector<float> style_code_frames(model::Generator& generator, const std::vector<const motion::Motion*>& clips,
                                     const std::vector<std::vector<float>>& features, const std::vector<ClipPair>& jobs,
                                     const std::vector<Blend>& blends, const GenerationSettings& settings,
                                     const model::ModelConfig& c, float gain) {
  const uint32_t K = c.latent;
  std::map<size_t, size_t> code_at;  // style clip -> its row in style_codes
  model::Clips style_clips;
  for (const Blend& blend : blends)
    for (const auto& source : blend.sources) {
      if (source.style == kNoStyleClip || code_at.count(source.style)) continue;
      code_at[source.style] = code_at.size();
      style_clips.features.insert(style_clips.features.end(), features[source.style].begin(), features[source.style].end());
      style_clips.frames.push_back(uint32_t(clips[source.style]->frame_count));
    }
  const std::vector<float> style_codes = style_clips.frames.empty() ? std::vector<float>() : generator.style_codes(style_clips);
  model::Clips content;
  std::vector<float> frame_codes;
  for (size_t j = 0; j < jobs.size(); ++j) {
    const auto& f = features[jobs[j].content];
    content.features.insert(content.features.end(), f.begin(), f.end());
    content.frames.push_back(uint32_t(clips[jobs[j].content]->frame_count));
    const Blend& blend = blends[j];
    const size_t n = blend.sources.size(), frames = blend.weights.size() / n;
    for (size_t frame = 0; frame < frames; ++frame) {
      frame_codes.resize(frame_codes.size() + K, 0.0f);
      float* code = frame_codes.data() + frame_codes.size() - K;
      for (size_t s = 0; s < n; ++s) {
        const float w = blend.weights[frame * n + s];
        if (w == 0.0f) continue;
        const auto& source = blend.sources[s];
        const float* from = source.style != kNoStyleClip ? style_codes.data() + code_at.at(source.style) * K
                                                         : settings.style_statistics.data() + size_t(source.emotion) * 2 * K;
        for (uint32_t k = 0; k < K; ++k) code[k] += w * from[k];
      }
    }
  }
  const FrameConditioning conditioning = frame_conditioning(blends, c, gain);
  return generator.stylize_with_codes(content, frame_codes, conditioning.gains);
}

// The feet of each content clip of the jobs, on its own skeleton (the map it was retargeted by,
// else its skeleton's own). A clip whose legs cannot be found (a skeleton that is no humanoid's)
// keeps its content's root path, and `tell` says so.
std::map<size_t, std::optional<motion::Feet>> content_feet(const std::vector<motion::Motion>& given,
                                                           const std::vector<std::string>& names,
                                                           const std::vector<ClipPair>& jobs, const ModelClips& on_model,
                                                           const GenerationSettings& settings) {
  std::map<size_t, std::optional<motion::Feet>> feet;
  for (const ClipPair& job : jobs) {
    if (feet.count(job.content)) continue;
    const motion::Motion& m = given[job.content];
    try {
      const motion::JointMap map = on_model.maps[job.content] ? *on_model.maps[job.content]
                                                              : motion::find_joint_map(m.skeleton, names[job.content]);
      feet.emplace(job.content, motion::find_feet(m, map));
    } catch (const std::exception& e) {
      feet.emplace(job.content, std::nullopt);
      if (settings.tell)
        settings.tell(names[job.content] + ": its feet are not kept planted, the content's root path stays as it is: " +
                      e.what() + "\n");
    }
  }
  return feet;
}

}  // namespace

std::vector<motion::Motion> generate(model::Model& model, const std::vector<motion::Motion>& given,
                                     const std::vector<std::string>& names, const std::vector<ClipPair>& jobs,
                                     const GenerationSettings& settings) {
  const model::ModelConfig& c = model.config();
  if (!c.is_stylizer())
    throw std::runtime_error("generation needs a style-transfer model; this is an " + model::to_string(c.kind) + " model");
  if (names.size() != given.size()) throw std::invalid_argument("generate: one name per clip");
  const float gain = settings.gain.value_or(c.gain);
  if (!(gain >= 0.0f && gain <= kMaxGain))
    throw std::invalid_argument("gain must lie in [0, " + std::to_string(int(kMaxGain)) + "], got " + std::to_string(gain));
  std::vector<Blend> blends;
  for (const auto& job : jobs) {
    if (!(job.alpha >= 0.0f && job.alpha <= 1.0f))
      throw std::invalid_argument("alpha must lie in [0, 1], got " + std::to_string(job.alpha));
    if (job.content >= given.size())
      throw std::invalid_argument("generate: a pair names clip " + std::to_string(job.content) + " of " +
                                  std::to_string(given.size()));
    const motion::Motion& content = given[job.content];
    if (!job.style_weights.empty()) {
      if (job.style_weights.size() != content.frame_count * c.styles.size())
        throw std::invalid_argument(names[job.content] + ": style weights of " + std::to_string(job.style_weights.size()) +
                                    " values, expected one row per frame over the model's styles (" +
                                    std::to_string(content.frame_count) + " x " + std::to_string(c.styles.size()) + ")");
      for (size_t f = 0; f < content.frame_count; ++f) {
        double sum = 0;
        for (size_t k = 0; k < c.styles.size(); ++k) {
          const float w = job.style_weights[f * c.styles.size() + k];
          if (!(w >= 0.0f && w <= 1.0f))
            throw std::invalid_argument("style weights: frame " + std::to_string(f) + ", style '" + c.styles[k] +
                                        "': expected a weight in [0, 1], got " + std::to_string(w));
          sum += w;
        }
        if (std::abs(sum - 1.0) > 1e-4)
          throw std::invalid_argument("style weights: frame " + std::to_string(f) + "'s weights sum to " +
                                      std::to_string(sum) + ", expected 1");
      }
    }
    for (size_t k = 1; k < job.track.size(); ++k)
      if (!(job.track[k].seconds > job.track[k - 1].seconds))
        throw std::invalid_argument("generate: the keys of an emotion track go in time order (key " + std::to_string(k + 1) + ")");
    blends.push_back(blend_of(job, content.frame_count, content.frame_time, uint32_t(c.styles.size())));
    for (const auto& source : blends.back().sources) {
      if (source.emotion >= c.labels)
        throw std::invalid_argument("style index " + std::to_string(source.emotion) + " is not one of the model's " +
                                    std::to_string(c.labels) + " labels");
      if (source.style != kNoStyleClip && source.style >= given.size())
        throw std::invalid_argument("generate: a pair names clip " + std::to_string(source.style) + " of " +
                                    std::to_string(given.size()));
      if (source.intensity && c.residual && source.emotion == 0)
        throw std::invalid_argument("the neutral style '" + c.styles[0] +
                                    "' is the content as it is: it takes no intensity");
      if (source.intensity && !(*source.intensity >= 0.0f && *source.intensity <= kMaxGain))
        throw std::invalid_argument("intensity must lie in [0, " + std::to_string(int(kMaxGain)) + "], got " +
                                    std::to_string(*source.intensity));
      if (source_gain(source, c, gain) != 1.0f && !c.residual)
        throw std::invalid_argument("a gain other than 1 needs a residual model (it scales the change the decoder adds)");
      if (source.style == kNoStyleClip && (c.kind == model::ModelKind::StyleVae || c.kind == model::ModelKind::StyleCode)) {
        if (settings.style_statistics.empty())
          throw std::runtime_error("the model stores no style statistics (its checkpoint was written before they were "
                                   "stored): train it again, or give a style clip (--style)");
        if (settings.style_statistics.size() != c.styles.size() * 2 * c.latent)
          throw std::invalid_argument("generate: style statistics of another model (" +
                                      std::to_string(settings.style_statistics.size()) + " values, expected " +
                                      std::to_string(c.styles.size() * 2 * c.latent) + ")");
        if (std::isnan(settings.style_statistics[size_t(source.emotion) * 2 * c.latent]))
          throw std::runtime_error("the model saw no take in style '" + c.styles[source.emotion] +
                                   "', so it stores no statistics of it: give a style clip (--style)");
      }
    }
  }
  const ModelClips on_model = on_model_skeleton(given, names, settings);
  const auto feet = settings.foot_contact ? content_feet(given, names, jobs, on_model, settings)
                                          : std::map<size_t, std::optional<motion::Feet>>{};
  const auto& clips = on_model.clips;
  const auto features = clip_features(clips, names, c);

  model::Generator generator(model);
  const std::vector<float> decoded =
      c.kind == model::ModelKind::Temporal    ? temporal_frames(generator, clips, features, jobs, blends, c, gain)
      : c.kind == model::ModelKind::StyleCode ? style_code_frames(generator, clips, features, jobs, blends, settings, c, gain)
                                              : style_vae_frames(generator, clips, features, jobs, blends, settings, c, gain);
  for (size_t k = 0; k < decoded.size(); ++k)
    if (!std::isfinite(decoded[k]))
      throw std::runtime_error("generation gave a non-finite feature (frame row " + std::to_string(k / c.features) +
                               "): the model's weights or the clips are not usable");

  std::vector<motion::Motion> out;
  size_t row = 0;
  for (const ClipPair& job : jobs) {
    const motion::Motion& content = *clips[job.content];
    auto layout = motion::feature_layout(content.skeleton);
    std::vector<float> frames(decoded.begin() + row * c.features, decoded.begin() + (row + content.frame_count) * c.features);
    row += content.frame_count;
    motion::Motion generated = motion::motion_from_features(frames, content.frame_count, content, layout);
    const auto& back = on_model.back[job.content];
    if (back) generated = back->apply_change(given[job.content], content, generated);
    if (settings.foot_contact)
      if (const auto& f = feet.at(job.content)) generated = motion::keep_feet_planted(given[job.content], generated, *f);
    out.push_back(std::move(generated));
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
  for (const auto& job : jobs) {
    ClipPair pair{add(job.content), job.style.empty() ? kNoStyleClip : add(job.style), job.emotion, job.alpha};
    for (const auto& key : job.track)
      pair.track.push_back({key.seconds, key.style.empty() ? kNoStyleClip : add(key.style), key.emotion, key.intensity});
    pairs.push_back(pair);
  }
  auto out = generate(model, motion::load_motions(entries), names, pairs, settings);
  for (size_t j = 0; j < jobs.size(); ++j)
    if (!jobs[j].out.empty()) motion::write_bvh(out[j], jobs[j].out);
  return out;
}

}  // namespace emovae::run
