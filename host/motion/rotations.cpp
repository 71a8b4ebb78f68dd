#include "host/motion/rotations.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

namespace emovae::motion {
namespace {

// Columns (within the joint's channels) of its rotation channels, and their axes.
struct RotationChannels {
  std::array<size_t, 3> column{};
  std::array<int, 3> axis{};
  size_t count = 0;
};

RotationChannels rotation_channels(const Joint& joint) {
  RotationChannels r;
  for (size_t c = 0; c < joint.channels.size(); ++c)
    if (is_rotation(joint.channels[c])) {
      if (r.count < 3) {
        r.column[r.count] = c;
        r.axis[r.count] = channel_axis(joint.channels[c]);
      }
      ++r.count;
    }
  return r;
}

double wrap_near(double angle, double reference) {
  return angle + 360.0 * std::round((reference - angle) / 360.0);
}

}  // namespace

glm::dmat3 local_rotation(const Joint& joint, const double* frame) {
  glm::dmat4 rotation(1.0);
  for (size_t c = 0; c < joint.channels.size(); ++c) {
    const Channel channel = joint.channels[c];
    if (!is_rotation(channel)) continue;
    glm::dvec3 axis(0.0);
    axis[channel_axis(channel)] = 1.0;
    rotation = glm::rotate(rotation, glm::radians(frame[joint.first_channel + c]), axis);
  }
  return glm::dmat3(rotation);
}

bool has_full_rotation(const Joint& joint) {
  const RotationChannels r = rotation_channels(joint);
  return r.count == 3 && r.axis[0] != r.axis[1] && r.axis[1] != r.axis[2] && r.axis[0] != r.axis[2];
}

void write_local_rotation(const Joint& joint, const glm::dmat3& rotation, double* frame, const double* near) {
  if (!has_full_rotation(joint))
    throw std::invalid_argument("joint '" + joint.name + "' has no three distinct rotation channels to write a rotation into");
  const RotationChannels r = rotation_channels(joint);
  const int i = r.axis[0], j = r.axis[1], k = r.axis[2];
  // R = R_i(a) R_j(b) R_k(c). With s = +1 for a cyclic order (XYZ, YZX, ZXY) and -1 otherwise:
  // R(i,k) = s sin b, R(j,k) = -s sin a cos b, R(k,k) = cos a cos b, R(i,j) = -s cos b sin c,
  // R(i,i) = cos b cos c. glm is column-major: R(row, col) = rotation[col][row].
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  auto R = [&](int row, int col) { return rotation[col][row]; };
  const double b = std::asin(std::clamp(s * R(i, k), -1.0, 1.0));
  double a, c;
  if (std::hypot(R(j, k), R(k, k)) > 1e-12) {
    a = std::atan2(-s * R(j, k), R(k, k));
    c = std::atan2(-s * R(i, j), R(i, i));
  } else {  // gimbal lock: only a + s c is defined; put it all in a
    c = 0.0;
    a = std::atan2(s * R(k, j), R(j, j));
  }
  constexpr double deg = 180.0 / std::numbers::pi;
  std::array<double, 3> first{a * deg, b * deg, c * deg};
  std::array<double, 3> chosen = first;
  if (near) {
    // The other triple giving the same rotation: (a + 180, 180 - b, c + 180).
    std::array<double, 3> second{first[0] + 180.0, 180.0 - first[1], first[2] + 180.0};
    double cost[2] = {0.0, 0.0};
    for (std::array<double, 3>* t : {&first, &second})
      for (size_t n = 0; n < 3; ++n) {
        const double reference = near[joint.first_channel + r.column[n]];
        (*t)[n] = wrap_near((*t)[n], reference);
        cost[t == &second] += std::abs((*t)[n] - reference);
      }
    chosen = cost[1] < cost[0] ? second : first;
  }
  for (size_t n = 0; n < 3; ++n) frame[joint.first_channel + r.column[n]] = chosen[n];
}

}  // namespace emovae::motion
