#pragma once
// A frame <-> the model's feature vector (docs/method.md, Data). Position channels are
// dropped from the features and kept aside (they carry the root trajectory); every rotation
// channel theta becomes the pair (cos theta, sin theta), in the file's channel order:
//   features[2k] = cos(theta_k), features[2k + 1] = sin(theta_k),
// k counting the rotation channels joint by joint in the order they appear in the file. For the
// data set's 22 joints x 3 rotations that is 132 values. The inverse is theta = atan2(sin, cos)
// in degrees, in (-180, 180].
#include <vector>

#include "host/motion/bvh.h"

namespace emovae::motion {

struct FeatureLayout {
  std::vector<size_t> rotation_columns;  // frame columns of the rotation channels, in feature order
  std::vector<size_t> position_columns;  // frame columns of the position channels
  size_t feature_count() const { return 2 * rotation_columns.size(); }
};

FeatureLayout feature_layout(const Skeleton& skeleton);

// Frames x feature_count floats, row-major.
std::vector<float> motion_features(const Motion& motion, const FeatureLayout& layout);

// A motion with `skeleton`-shaped frames built from features (frames x feature_count) and the
// position channels of `trajectory` (frame f uses trajectory frame min(f, its last): the
// content clip's root path, held at its end if the output is longer).
Motion motion_from_features(const std::vector<float>& features, size_t frames, const Motion& trajectory,
                            const FeatureLayout& layout);

}  // namespace emovae::motion
