#pragma once
// Generation jobs: content clip + style clip (+ emotion, alpha) -> an emotional version of the
// content clip, written as BVH with the content clip's hierarchy, frame time and root path.
// All jobs of a call go through the device together: unique clips encoded once, one AdaIN per
// pair, one decoder pass over every output frame, in replayed chunks.
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "host/model/generator.h"
#include "host/motion/bvh.h"

namespace emovae::run {

// One key of an emotion along the content clip (run/emotion_track.h): from `seconds` on, the
// conditioning of a style clip (none: the model's stored statistics of `emotion`), `emotion`'s
// label and the change's gain `intensity` (unset: the settings' gain), linear to the next key.
// A key in the neutral style (label 0) is the content as it is: on a residual model its change
// is none, and it takes no intensity.
template <class Clip>
struct StyleKey {
  double seconds = 0.0;
  Clip style{};
  uint32_t emotion = 0;
  std::optional<float> intensity;
};

struct GenerationJob {
  // style empty: no style clip, the model's stored statistics of `emotion` (a style-code model:
  // that style's mean code; a temporal model reads no style clip in any case).
  std::filesystem::path content, style;
  uint32_t emotion = 0;  // the style clip's label: an index of the model's styles (ModelConfig::styles)
  float alpha = 0.3f;
  std::filesystem::path out;  // empty: not written
  // Emotion along the clip, in place of style and emotion: keys in time order (check_track).
  std::vector<StyleKey<std::filesystem::path>> track;
};

struct GenerationSettings {
  bool sample = false;  // z = mu + sigma * eps instead of the encoder means
  uint64_t seed = 1;
  std::string skeleton;  // the model's Skeleton::signature(); empty: only the feature count is checked
  // A residual model's change is added this many times: 1 as trained, more to strengthen the
  // emotion, less to soften it (other models: must be 1). Unset: the model's own (config.gain).
  std::optional<float> gain;
  // The model's skeleton in a typical pose (TrainingState::rig, BVH text). With it, clips of
  // another humanoid skeleton are retargeted onto the model's (motion/retarget.h) and the
  // generated clips written back on the content clip's own skeleton; without it they are refused.
  std::string rig;
  // A joint map file for those clips (motion::read_joint_map); empty: built in or guessed.
  std::filesystem::path joint_map;
  // Told the joint map of each retargeted clip, for a person to check (may be empty).
  std::function<void(const std::string&)> tell;
  // Keep the feet where the content clip plants them (motion/foot_contact.h): the root path
  // follows the generated legs and IK holds each planted foot. Off: the content's root path as is.
  bool foot_contact = true;
  // The model's style statistics by label (TrainingState::style_statistics): what a job without
  // a style clip is mixed with. Empty: such jobs are refused (a checkpoint written before them).
  std::vector<float> style_statistics;
};

// What evaluation, pictures and reports choose of generation beyond the model's own settings.
struct GenerationChoice {
  std::optional<float> gain;  // unset: the model's own (config.gain)
  bool foot_contact = true;   // GenerationSettings::foot_contact
};
// The settings they generate with: encoder means, seed 1, the model's skeleton and `choice`.
GenerationSettings evaluation_settings(const std::string& skeleton, const GenerationChoice& choice);

// The largest gain generation takes: beyond it a residual model's change is no longer motion.
constexpr float kMaxGain = 10.0f;

// The generated motions in job order; those with an `out` path are also written (atomically).
// Refuses clips of a skeleton that cannot be mapped onto the model's, naming the file, alpha or
// gain out of range ([0, 1], [0, kMaxGain]). Keeping feet, a content clip whose legs cannot be
// found (a skeleton no joint map knows) keeps its root path, and settings.tell says so.
std::vector<motion::Motion> generate(model::Model& model, const std::vector<GenerationJob>& jobs,
                                     const GenerationSettings& settings);

// The same for clips already in memory (the Python API): pairs of indices into `clips`; `names`
// (one per clip: a file name, or what the caller calls it) name a refused clip. Nothing is written.
// A pair's style index kNoStyleClip: the model's stored statistics of its emotion, no clip.
constexpr size_t kNoStyleClip = size_t(-1);
struct ClipPair {
  size_t content = 0, style = 0;
  uint32_t emotion = 0;
  float alpha = 0.3f;
  // Emotion along the clip, in place of style and emotion: keys in time order (check_track).
  std::vector<StyleKey<size_t>> track;
  // Or each content frame's weights over the model's styles (frames x styles, each row
  // non-negative and summing to 1), each style by its stored statistics.
  std::vector<float> style_weights;
};
std::vector<motion::Motion> generate(model::Model& model, const std::vector<motion::Motion>& clips,
                                     const std::vector<std::string>& names, const std::vector<ClipPair>& pairs,
                                     const GenerationSettings& settings);

// The label of a style clip, an index of `styles`, from its data set file name
// ({prefix}{content}_{style}_{id}, e.g. dataset-1_walk_sad_001); none when the name does not
// follow the scheme or its style is not one of them.
std::optional<uint32_t> style_from_name(const std::filesystem::path& path, const data::StyleNames& styles);

}  // namespace emovae::run
