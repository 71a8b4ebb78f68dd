#pragma once
// Every clip of the data set, read once, with its labels and both recognizers' descriptors:
// what the recognizers train on, and the real takes generated clips are compared with.
#include <filesystem>
#include <functional>
#include <vector>

#include "host/eval/recognizers.h"
#include "host/motion/dataset.h"

namespace emovae::eval {

class RealClips {
 public:
  // `styles`: the labels the emotion (style) recognizers tell apart, a model's (ModelConfig::styles).
  RealClips(const motion::DatasetIndex& index, const data::StyleNames& styles);
  const motion::DatasetIndex& index() const { return index_; }
  const data::StyleNames& styles() const { return styles_; }
  size_t size() const { return motions_.size(); }
  const motion::MotionEntry& entry(size_t i) const { return index_.motions[i]; }
  const motion::Motion& motion(size_t i) const { return motions_[i]; }
  const ClipDescriptors& descriptors(size_t i) const { return descriptors_[i]; }
  int emotion(size_t i) const { return emotions_[i]; }  // an index of styles(), -1 for other styles
  int content(size_t i) const { return contents_[i]; }  // an index of index().contents
  size_t find(const std::filesystem::path& bvh) const;  // throws naming the file when it is not one of them

  // Recognizers trained on the clips that `keep` accepts.
  Recognizers recognizers(const std::function<bool(size_t)>& keep) const;

  // Each recognizer's accuracy on real clips it was not trained on: emotion with one content's
  // clips left out at a time, content with one style's.
  struct Accuracy {
    std::array<CrossValidation, kRecognizers> emotion, content;
    int emotion_classes = 0, content_classes = 0;  // what chance is: one in so many
  };
  Accuracy cross_validate() const;

 private:
  const motion::DatasetIndex& index_;
  data::StyleNames styles_;
  std::vector<motion::Motion> motions_;
  std::vector<ClipDescriptors> descriptors_;
  std::vector<int> emotions_, contents_;
};

}  // namespace emovae::eval
