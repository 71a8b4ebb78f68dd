#include "host/eval/scores.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "host/motion/features.h"
#include "host/motion/foot_contact.h"
#include "host/motion/joint_map.h"
#include "host/run/weak_pairs.h"

namespace emovae::eval {

Figures summarize(const std::vector<ClipScore>& clips, size_t targets) {
  Figures f;
  for (int r = 0; r < kRecognizers; ++r)
    for (auto* share : {&f.emotion[r], &f.content[r], &f.both[r]}) share->assign(targets, 0.0);
  f.closeness.assign(targets, 0.0);
  // Figures a clip may lack (NaN: a score file of an older sweep, a clip without an FID): means
  // over the clips that have them.
  struct Optional {
    std::vector<double>& mean;
    double ClipScore::*value;
    std::vector<size_t> count;
  };
  std::array<Optional, 5> optional{{{f.frame_change, &ClipScore::frame_change, {}},
                                    {f.content_frame_change, &ClipScore::content_frame_change, {}},
                                    {f.skate, &ClipScore::skate, {}},
                                    {f.content_skate, &ClipScore::content_skate, {}},
                                    {f.fid, &ClipScore::fid, {}}}};
  for (Optional& o : optional) {
    o.mean.assign(targets, 0.0);
    o.count.assign(targets, 0);
  }
  f.clips.assign(targets, 0);
  for (const ClipScore& c : clips) {
    if (c.emotion < 1 || c.emotion > targets)
      throw std::invalid_argument("a scored clip's target " + std::to_string(c.emotion) + " is not one of the " +
                                  std::to_string(targets) + " styles");
    const size_t e = c.emotion - 1;
    for (int r = 0; r < kRecognizers; ++r) {
      f.emotion[r][e] += c.emotion_hit[r];
      f.content[r][e] += c.content_hit[r];
      f.both[r][e] += c.emotion_hit[r] && c.content_hit[r];
    }
    f.closeness[e] += c.closeness;
    for (Optional& o : optional)
      if (std::isfinite(c.*o.value)) {
        o.mean[e] += c.*o.value;
        ++o.count[e];
      }
    ++f.clips[e];
  }
  for (size_t e = 0; e < targets; ++e) {
    const double n = double(std::max<size_t>(1, f.clips[e]));
    for (int r = 0; r < kRecognizers; ++r) {
      f.emotion[r][e] /= n;
      f.content[r][e] /= n;
      f.both[r][e] /= n;
    }
    f.closeness[e] /= n;
    for (Optional& o : optional) o.mean[e] = o.count[e] ? o.mean[e] / double(o.count[e]) : NAN;
  }
  return f;
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

namespace {
double rotation_difference(const motion::Motion& a, size_t fa, const motion::Motion& b, size_t fb,
                           const std::vector<size_t>& columns) {
  double sum = 0;
  for (size_t c : columns) sum += std::abs(std::remainder(a.frame(fa)[c] - b.frame(fb)[c], 360.0));
  return sum;
}
}  // namespace

double closeness(const motion::Motion& a, const motion::Motion& b) {
  if (a.frame_count != b.frame_count || !a.skeleton.same_layout(b.skeleton))
    throw std::invalid_argument("closeness compares clips of one skeleton and length");
  const auto columns = motion::feature_layout(a.skeleton).rotation_columns;
  double sum = 0;
  for (size_t f = 0; f < a.frame_count; ++f) sum += rotation_difference(a, f, b, f, columns);
  return sum / double(a.frame_count * columns.size());
}

double aligned_closeness(const motion::Motion& a, const motion::Motion& b) {
  if (!a.skeleton.same_layout(b.skeleton)) throw std::invalid_argument("closeness compares clips of one skeleton");
  const auto layout = motion::feature_layout(a.skeleton);
  const auto fa = motion::motion_features(a, layout), fb = motion::motion_features(b, layout);
  const auto path = run::align_clips(fa.data(), uint32_t(a.frame_count), fb.data(), uint32_t(b.frame_count),
                                     uint32_t(layout.feature_count()));
  double sum = 0;
  for (size_t f = 0; f < a.frame_count; ++f) sum += rotation_difference(a, f, b, path[f], layout.rotation_columns);
  return sum / double(a.frame_count * layout.rotation_columns.size());
}

double frame_change(const motion::Motion& clip) {
  if (clip.frame_count < 2) return 0;
  const auto columns = motion::feature_layout(clip.skeleton).rotation_columns;
  double sum = 0;
  for (size_t f = 1; f < clip.frame_count; ++f) sum += rotation_difference(clip, f, clip, f - 1, columns);
  return sum / double((clip.frame_count - 1) * columns.size());
}

double planted_skate(const motion::Motion& clip, const motion::Motion& content) {
  motion::Feet feet;
  try {
    feet = motion::find_feet(content, motion::find_joint_map(content.skeleton, "the content clip"));
  } catch (const std::exception&) {
    return NAN;  // a skeleton whose legs are not known: not measured
  }
  return motion::foot_skate(clip, feet, motion::planted_frames(content, feet));
}

Spread spread(const std::vector<double>& values) {
  if (values.empty()) return {NAN, NAN, NAN};
  Spread s{0, values[0], values[0]};
  for (double v : values) {
    s.mean += v / double(values.size());
    s.low = std::min(s.low, v);
    s.high = std::max(s.high, v);
  }
  return s;
}

std::vector<std::string> figure_names(const std::string& target) {
  std::vector<std::string> names;
  for (int r = 0; r < kRecognizers; ++r)
    for (const std::string& what : {target, std::string("content"), std::string("both")})
      names.push_back(what + " (" + recognizer_name(r) + ")");
  names.push_back("closeness (degrees)");
  names.push_back("frame change (degrees)");
  names.push_back("content's frame change (degrees)");
  names.push_back("skate (cm/s)");
  names.push_back("content's skate (cm/s)");
  names.push_back("FID");
  return names;
}

std::vector<double> figure_values(const Figures& f) {
  std::vector<double> v;
  for (int r = 0; r < kRecognizers; ++r)
    for (const auto* share : {&f.emotion[r], &f.content[r], &f.both[r]}) v.push_back(mean_of(*share));
  for (const auto* figure : {&f.closeness, &f.frame_change, &f.content_frame_change, &f.skate, &f.content_skate, &f.fid})
    v.push_back(mean_of(*figure));
  return v;
}

std::vector<Spread> figure_spreads(const std::vector<Figures>& seeds) {
  std::vector<std::vector<double>> per_seed;
  for (const Figures& f : seeds) per_seed.push_back(figure_values(f));
  std::vector<Spread> out;
  for (size_t k = 0; k < figure_names().size(); ++k) {
    std::vector<double> v;
    for (const auto& values : per_seed) v.push_back(values[k]);
    out.push_back(spread(v));
  }
  return out;
}

std::string spread_text(const Spread& s, bool share, const char* format) {
  auto text = [&](double v) {
    char b[48];
    std::snprintf(b, sizeof b, share ? "%.1f" : format, share ? 100 * v : v);
    return std::string(b);
  };
  const std::string unit = share ? "%" : "";
  if (s.low == s.high) return text(s.mean) + unit;
  return text(s.mean) + unit + " (" + text(s.low) + "-" + text(s.high) + ")";
}

std::string figure_text(size_t k, const Spread& s) {
  // The shares, then closeness, the two frame changes, the two skates, FID.
  constexpr size_t kShares = 3 * kRecognizers;
  if (k < kShares) return spread_text(s, true);
  if (k == kShares) return spread_text(s, false, "%.1f");
  if (k <= kShares + 2) return spread_text(s, false, "%.2f");
  if (k <= kShares + 4) return spread_text(s, false, "%.1f");
  return spread_text(s, false, "%.3f");
}

}  // namespace emovae::eval
