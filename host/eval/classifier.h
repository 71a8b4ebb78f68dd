#pragma once
// Recognisers for what FID cannot show: which emotion, and which content, a clip shows.
// A clip is cut into windows of frames (so the classifier sees motion over time, not one pose);
// each window is described by the mean, the standard deviation and the mean absolute
// frame-to-frame change of every feature; a multinomial logistic regression (standardised
// inputs, L2 penalty, trained with Adam in Eigen) classifies windows, and a clip's class is the
// argmax of its windows' mean probabilities.
#include <Eigen/Core>
#include <algorithm>
#include <string>
#include <vector>

namespace emovae::eval {

struct WindowOptions {
  uint32_t window = 16;  // frames (about half a second at 30 fps)
  uint32_t stride = 8;
};

// Rows of window descriptors (3 * dims values each) of one clip (frames x dims features).
Eigen::MatrixXd window_descriptors(const std::vector<float>& features, size_t frames, size_t dims,
                                   const WindowOptions& options = {});

class ClipClassifier {
 public:
  // One descriptor matrix per training clip, with its class.
  void fit(const std::vector<Eigen::MatrixXd>& clips, const std::vector<int>& labels, int classes,
           double l2 = 1e-3, int iterations = 400);
  int predict(const Eigen::MatrixXd& clip) const;
  Eigen::VectorXd probabilities(const Eigen::MatrixXd& clip) const;  // mean over the clip's windows

 private:
  Eigen::MatrixXd logits(const Eigen::MatrixXd& windows) const;
  Eigen::RowVectorXd mean_, scale_;
  Eigen::MatrixXd weights_;  // (inputs + 1) x classes, last row the bias
};

struct CrossValidation {
  double clip_accuracy = 0;  // held-out clips classified right
  size_t clips = 0, folds = 0;
};

// Held-out accuracy with whole groups held out together (fold k = every clip of group k), so a
// motion is never split between training and testing. Any classifier with fit(clips, labels,
// classes) and predict(clip).
template <class Classifier = ClipClassifier>
CrossValidation cross_validate(const std::vector<Eigen::MatrixXd>& clips, const std::vector<int>& labels,
                               const std::vector<int>& groups, int classes) {
  CrossValidation result;
  std::vector<int> folds(groups);
  std::sort(folds.begin(), folds.end());
  folds.erase(std::unique(folds.begin(), folds.end()), folds.end());
  size_t right = 0;
  for (int fold : folds) {
    std::vector<Eigen::MatrixXd> train;
    std::vector<int> train_labels;
    for (size_t i = 0; i < clips.size(); ++i)
      if (groups[i] != fold) {
        train.push_back(clips[i]);
        train_labels.push_back(labels[i]);
      }
    if (train.empty()) continue;
    Classifier classifier;
    classifier.fit(train, train_labels, classes);
    for (size_t i = 0; i < clips.size(); ++i)
      if (groups[i] == fold) {
        right += classifier.predict(clips[i]) == labels[i];
        ++result.clips;
      }
    ++result.folds;
  }
  result.clip_accuracy = result.clips ? double(right) / double(result.clips) : 0.0;
  return result;
}

}  // namespace emovae::eval
