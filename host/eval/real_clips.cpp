#include "host/eval/real_clips.h"

#include <algorithm>
#include <stdexcept>


namespace emovae::eval {
namespace {
int position(const std::vector<std::string>& list, const std::string& name) {
  auto it = std::find(list.begin(), list.end(), name);
  return it == list.end() ? -1 : int(it - list.begin());
}
}  // namespace

RealClips::RealClips(const motion::DatasetIndex& index, const data::StyleNames& styles)
    : index_(index), styles_(styles), motions_(motion::load_motions(index.motions)) {
  for (size_t i = 0; i < motions_.size(); ++i) {
    descriptors_.push_back(describe(motions_[i]));
    emotions_.push_back(position(styles_, index.motions[i].style));
    contents_.push_back(position(index.contents, index.motions[i].content));
  }
}

size_t RealClips::find(const std::filesystem::path& bvh) const {
  for (size_t i = 0; i < index_.motions.size(); ++i)
    if (index_.motions[i].bvh == bvh) return i;
  throw std::invalid_argument(bvh.string() + ": not a clip of the data set at " + index_.root.string());
}

Recognizers RealClips::recognizers(const std::function<bool(size_t)>& keep) const {
  std::vector<const ClipDescriptors*> clips;
  std::vector<int> emotions, contents;
  for (size_t i = 0; i < size(); ++i)
    if (keep(i)) {
      clips.push_back(&descriptors_[i]);
      emotions.push_back(emotions_[i]);
      contents.push_back(contents_[i]);
    }
  return Recognizers(clips, emotions, int(styles_.size()), contents, int(index_.contents.size()));
}

RealClips::Accuracy RealClips::cross_validate() const {
  std::vector<Eigen::MatrixXd> angle_e, pose_e, angle_c, pose_c;
  std::vector<int> emotion_labels, emotion_groups, content_labels, content_groups;
  for (size_t i = 0; i < size(); ++i) {
    if (emotions_[i] >= 0) {
      angle_e.push_back(descriptors_[i].angles);
      pose_e.push_back(descriptors_[i].poses);
      emotion_labels.push_back(emotions_[i]);
      emotion_groups.push_back(contents_[i]);
    }
    angle_c.push_back(descriptors_[i].angles);
    pose_c.push_back(descriptors_[i].poses);
    content_labels.push_back(contents_[i]);
    content_groups.push_back(position(index_.styles, index_.motions[i].style));
  }
  const int emotion_classes = int(styles_.size()), content_classes = int(index_.contents.size());
  Accuracy a;
  a.emotion_classes = emotion_classes;
  a.content_classes = content_classes;
  a.emotion = {eval::cross_validate<ClipClassifier>(angle_e, emotion_labels, emotion_groups, emotion_classes),
               eval::cross_validate<NeighbourClassifier>(pose_e, emotion_labels, emotion_groups, emotion_classes)};
  a.content = {eval::cross_validate<ClipClassifier>(angle_c, content_labels, content_groups, content_classes),
               eval::cross_validate<NeighbourClassifier>(pose_c, content_labels, content_groups, content_classes)};
  return a;
}

}  // namespace emovae::eval
