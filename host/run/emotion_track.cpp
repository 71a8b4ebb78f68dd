#include "host/run/emotion_track.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "host/run/generation.h"

namespace emovae::run {

namespace {

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// The whole of `text` as a number, or none.
std::optional<double> number(const std::string& text) {
  const std::string t = trim(text);
  double value = 0;
  const auto [end, error] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (t.empty() || error != std::errc() || end != t.data() + t.size()) return std::nullopt;
  return value;
}

std::string describe(const TrackKey& key) {
  std::string s = key.name;
  if (key.intensity) s += "*" + std::to_string(*key.intensity);
  return s + "@" + std::to_string(key.seconds);
}

}  // namespace

std::vector<TrackKey> parse_track(const std::string& text, const std::string& what) {
  std::vector<TrackKey> keys;
  size_t start = 0;
  for (size_t k = 1;; ++k) {
    const size_t comma = text.find(',', start);
    const std::string field = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::string where = what + ": key " + std::to_string(k) + " '" + trim(field) + "'";
    TrackKey key;
    std::string rest = field;
    // The time after the last '@', the intensity after the last '*' before it: a path keeps any others.
    if (const size_t at = rest.rfind('@'); at != std::string::npos) {
      const auto seconds = number(rest.substr(at + 1));
      if (!seconds) throw std::runtime_error(where + ": expected a time in seconds after '@'");
      key.seconds = *seconds;
      rest.resize(at);
    } else if (comma != std::string::npos || start > 0) {
      throw std::runtime_error(where + ": expected name[*intensity]@seconds (each key of a track has a time)");
    }
    if (const size_t star = rest.rfind('*'); star != std::string::npos) {
      const auto intensity = number(rest.substr(star + 1));
      if (!intensity) throw std::runtime_error(where + ": expected an intensity after '*'");
      key.intensity = float(*intensity);
      rest.resize(star);
    }
    key.name = trim(rest);
    keys.push_back(key);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  check_track(keys, what);
  return keys;
}

void check_track(const std::vector<TrackKey>& keys, const std::string& what) {
  if (keys.empty()) throw std::runtime_error(what + ": no keys");
  for (size_t k = 0; k < keys.size(); ++k) {
    const TrackKey& key = keys[k];
    const std::string where = what + ": key " + std::to_string(k + 1) + " (" + describe(key) + ")";
    if (key.name.empty()) throw std::runtime_error(where + ": expected an emotion or a style clip before '*' or '@'");
    if (!std::isfinite(key.seconds) || key.seconds < 0)
      throw std::runtime_error(where + ": expected a time of 0 s or more");
    if (k > 0 && !(key.seconds > keys[k - 1].seconds))
      throw std::runtime_error(where + ": keys go in time order, each after the one before (key " + std::to_string(k) +
                               " is at " + std::to_string(keys[k - 1].seconds) + " s)");
    if (key.intensity && !(*key.intensity >= 0.0f && *key.intensity <= kMaxGain))
      throw std::runtime_error(where + ": expected an intensity in [0, " + std::to_string(int(kMaxGain)) + "]");
  }
}

std::vector<uint32_t> key_emotions(const std::vector<TrackKey>& keys, const data::StyleNames& styles,
                                   const std::string& what) {
  std::vector<uint32_t> emotions;
  for (size_t k = 0; k < keys.size(); ++k) {
    try {
      emotions.push_back(data::style_index(styles, keys[k].name));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(what + ": key " + std::to_string(k + 1) + " (" + describe(keys[k]) + "): " + e.what());
    }
  }
  return emotions;
}

bool is_track(const std::string& text) {
  return text.find_first_of(",@*") != std::string::npos;
}

std::vector<float> key_weights(const std::vector<double>& seconds, size_t frames, double frame_time) {
  const size_t n = seconds.size();
  std::vector<float> weights(frames * n, 0.0f);
  for (size_t f = 0; f < frames; ++f) {
    const double t = double(f) * frame_time;
    float* row = weights.data() + f * n;
    size_t next = 0;  // the first key after t
    while (next < n && seconds[next] <= t) ++next;
    if (next == 0) row[0] = 1.0f;
    else if (next == n) row[n - 1] = 1.0f;
    else {
      const double w = (t - seconds[next - 1]) / (seconds[next] - seconds[next - 1]);
      row[next - 1] = float(1.0 - w);
      row[next] = float(w);
    }
  }
  return weights;
}

}  // namespace emovae::run
