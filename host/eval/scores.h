#pragma once
// What is measured of each generated clip, and the figures of a set of them: how often the
// target emotion, the content, and both at once are recognised (by each recognizer), how close
// the clip stays to its content clip (mean absolute joint-angle difference, degrees), how much
// it and its content clip change from frame to frame (degrees: jitter shows here), how fast its
// and its content clip's planted feet slide (skate, cm/s on the data set), and its FID
// to the content clip in the evaluator's latent space. Figures per target (an emotion on
// Bandai-Namco-1, any style a model is conditioned on elsewhere), their mean, and their mean and
// range over seeds.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "host/eval/recognizers.h"
#include "host/motion/bvh.h"

namespace emovae::eval {

struct ClipScore {
  uint32_t emotion = 1;  // the target: an index of the model's styles (1.., the neutral one is 0)
  std::array<bool, kRecognizers> emotion_hit{}, content_hit{};
  double closeness = 0;  // degrees
  double frame_change = NAN, content_frame_change = NAN;  // degrees per frame (NaN: not measured)
  double skate = NAN, content_skate = NAN;  // cm/s over the content's planted frames (NaN: not measured, or none planted)
  double fid = NAN;
};

// Per target, [target - 1] (Bandai-Namco-1: angry, happy, sad, tired); shares in [0, 1].
struct Figures {
  std::array<std::vector<double>, kRecognizers> emotion, content, both;
  std::vector<double> closeness, frame_change, content_frame_change, skate, content_skate, fid;  // means of the measured
  std::vector<size_t> clips;
};
// `targets`: how many styles a clip may target (the model's styles but the neutral one).
Figures summarize(const std::vector<ClipScore>& clips, size_t targets);
double mean_of(const std::vector<double>& per_target);

// Mean absolute difference of the rotation channels, frame by frame (equal frame counts), the
// difference of two angles taken on the circle.
double closeness(const motion::Motion& a, const motion::Motion& b);
// The same after aligning b to a in time (run::align_clips on their features): for real takes
// of one content at different speeds.
double aligned_closeness(const motion::Motion& a, const motion::Motion& b);
// Mean absolute change of the rotation channels from one frame to the next (on the circle), in
// degrees per frame at the clip's own rate; 0 for a clip of one frame.
double frame_change(const motion::Motion& clip);
// Planted-foot skate (motion/foot_contact.h): the mean horizontal speed of `clip`'s toes over the
// frames where `content` (the same skeleton and length; the clip itself for a real take) has
// them planted, in the clip's units per second (cm/s on the data set); NaN where none is planted
// or the skeleton's legs cannot be found.
double planted_skate(const motion::Motion& clip, const motion::Motion& content);

// A figure over repetitions (seeds): its mean and range.
struct Spread {
  double mean = 0, low = 0, high = 0;
};
Spread spread(const std::vector<double>& values);

// The named figures of one row of a results table, in a fixed order, for CSV and Markdown:
// each recognizer's emotion, content and both (mean over the targets), closeness, the clips' and
// their content clips' frame change, the clips' and their content clips' skate, and FID (last).
// `target`: what the tables call a target (data::target_word: emotion, style).
std::vector<std::string> figure_names(const std::string& target = "emotion");
std::vector<double> figure_values(const Figures& f);
// Each named figure's spread over seeds, in figure_names' order.
std::vector<Spread> figure_spreads(const std::vector<Figures>& seeds);
// "mean (low-high)": a share in percent, or a number with `format`; the mean alone when the
// range is empty.
std::string spread_text(const Spread& s, bool share, const char* format = "%.3f");
// Figure k of figure_names() as a table shows it: shares in percent, closeness to 0.1 degree,
// frame changes to 0.01 degree, skate to 0.1 cm/s, FID to 0.001.
std::string figure_text(size_t k, const Spread& s);

}  // namespace emovae::eval
