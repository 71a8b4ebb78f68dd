#pragma once
// Emotion along a clip: keys at seconds, each an emotion (or a style clip) and an optional
// intensity, linear between keys and held before the first and after the last; written
// "normal@0,sad@1.5,happy*0.5@4" on the command line (--emotion, --style), given as a list of
// tuples in Python. Generation (run/generation.h) blends the model's conditioning frame by
// frame with these weights.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "host/data/styles.h"

namespace emovae::run {

struct TrackKey {
  std::string name;               // an emotion of the model, or a style clip's path
  double seconds = 0.0;           // where the key sits in the content clip
  std::optional<float> intensity;  // the change's gain there; unset: the model's (or --gain)
};

// Keys from "name[*intensity][@seconds],..." ("sad" alone: one key at 0). `what` names the flag
// or field in errors, which name the key and what was expected.
std::vector<TrackKey> parse_track(const std::string& text, const std::string& what);

// Refuses keys out of time order (each strictly after the one before), a negative or non-finite
// time, an intensity outside [0, kMaxGain], an empty name; `what` prefixes the error.
void check_track(const std::vector<TrackKey>& keys, const std::string& what);

// Each key's emotion as an index of `styles` (the model's); an unknown one is refused, naming
// the key and the model's styles.
std::vector<uint32_t> key_emotions(const std::vector<TrackKey>& keys, const data::StyleNames& styles,
                                   const std::string& what);

// Whether `text` is a track rather than a single name: a key with a time or intensity, or more than one.
bool is_track(const std::string& text);

// The weight of each key at each frame (frames x keys, each row summing to 1): frame f at
// f * frame_time seconds, linear between the two keys around it, the first key's before it, the
// last's after it. Keys in time order (check_track).
std::vector<float> key_weights(const std::vector<double>& seconds, size_t frames, double frame_time);

}  // namespace emovae::run
