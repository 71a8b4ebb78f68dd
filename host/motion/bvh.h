#pragma once
// BVH motion files: any hierarchy (ROOT / JOINT / End Site), any channels in any order per
// joint, any number of frames. Values are kept as doubles, exactly as parsed.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace emovae::motion {

enum class Channel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

const char* channel_name(Channel c);
inline bool is_rotation(Channel c) { return c >= Channel::Xrotation; }
inline int channel_axis(Channel c) { return static_cast<int>(c) % 3; }  // 0 = X, 1 = Y, 2 = Z

struct Joint {
  std::string name;
  int parent = -1;  // index into Skeleton::joints; -1 for a root
  glm::dvec3 offset{0.0};
  std::vector<Channel> channels;
  bool has_end_site = false;
  glm::dvec3 end_site{0.0};
  size_t first_channel = 0;  // column of this joint's first channel in a frame
};

struct Skeleton {
  std::vector<Joint> joints;  // depth-first file order: a parent always before its children
  size_t channel_count() const;
  // Same joint names, parents and channels (offsets may differ): frames are interchangeable.
  bool same_layout(const Skeleton& other) const;
  // Joint names, parents and channels as JSON text: what a model trained on this skeleton expects.
  std::string signature() const;
  // Empty when `signature` (from signature()) describes this layout, else the first difference.
  std::string difference_from(const std::string& signature) const;
};

struct Motion {
  Skeleton skeleton;
  double frame_time = 1.0 / 30.0;
  size_t frame_count = 0;
  std::vector<double> values;  // frame_count x channel_count, row-major
  const double* frame(size_t f) const { return values.data() + f * skeleton.channel_count(); }
  double* frame(size_t f) { return values.data() + f * skeleton.channel_count(); }
};

// A malformed file: the message names the file, the line and what was expected.
class BvhError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

Motion parse_bvh(const std::string& text, const std::string& source_name);
Motion read_bvh(const std::filesystem::path& path);
std::string format_bvh(const Motion& motion);
// Written to a temporary file beside `path` and renamed, so a failure leaves no partial file.
void write_bvh(const Motion& motion, const std::filesystem::path& path);

}  // namespace emovae::motion
