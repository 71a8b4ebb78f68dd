#include "host/motion/features.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace emovae::motion {

FeatureLayout feature_layout(const Skeleton& skeleton) {
  FeatureLayout layout;
  for (const Joint& joint : skeleton.joints)
    for (size_t c = 0; c < joint.channels.size(); ++c)
      (is_rotation(joint.channels[c]) ? layout.rotation_columns : layout.position_columns).push_back(joint.first_channel + c);
  return layout;
}

std::vector<float> motion_features(const Motion& motion, const FeatureLayout& layout) {
  const size_t n = layout.feature_count();
  std::vector<float> out(motion.frame_count * n);
  constexpr double kRadians = std::numbers::pi / 180.0;
  for (size_t f = 0; f < motion.frame_count; ++f) {
    const double* frame = motion.frame(f);
    for (size_t k = 0; k < layout.rotation_columns.size(); ++k) {
      double theta = frame[layout.rotation_columns[k]] * kRadians;
      out[f * n + 2 * k] = static_cast<float>(std::cos(theta));
      out[f * n + 2 * k + 1] = static_cast<float>(std::sin(theta));
    }
  }
  return out;
}

Motion motion_from_features(const std::vector<float>& features, size_t frames, const Motion& trajectory,
                            const FeatureLayout& layout) {
  const size_t n = layout.feature_count();
  if (features.size() != frames * n)
    throw std::invalid_argument("motion_from_features: " + std::to_string(features.size()) + " values are not " +
                                std::to_string(frames) + " frames of " + std::to_string(n) + " features");
  if (trajectory.frame_count == 0) throw std::invalid_argument("motion_from_features: the trajectory clip has no frames");
  Motion out;
  out.skeleton = trajectory.skeleton;
  out.frame_time = trajectory.frame_time;
  out.frame_count = frames;
  const size_t channels = out.skeleton.channel_count();
  out.values.assign(frames * channels, 0.0);
  constexpr double kDegrees = 180.0 / std::numbers::pi;
  for (size_t f = 0; f < frames; ++f) {
    const double* source = trajectory.frame(std::min(f, trajectory.frame_count - 1));
    double* frame = out.frame(f);
    for (size_t column : layout.position_columns) frame[column] = source[column];
    for (size_t k = 0; k < layout.rotation_columns.size(); ++k)
      frame[layout.rotation_columns[k]] = std::atan2(double(features[f * n + 2 * k + 1]), double(features[f * n + 2 * k])) * kDegrees;
  }
  return out;
}

}  // namespace emovae::motion
