#pragma once
// Two recognizers of emotion and of content, built differently so that a gain that shows under
// one only is seen as such:
// - "angles": multinomial logistic regression (classifier.h) on windows of the model's own
//   features (cos, sin of every joint angle): their mean, spread and frame-to-frame change;
// - "poses": k nearest neighbours on windows of body-relative joint positions from forward
//   kinematics (origin at the hips, facing turned to a fixed heading): their mean, spread and
//   speed. Other features, another kind of model, nothing learnt in common.
// Both are trained on real clips, and judge any clip of the data set's skeleton.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "host/eval/classifier.h"
#include "host/motion/bvh.h"

namespace emovae::eval {

constexpr int kRecognizers = 2;
const char* recognizer_name(int recognizer);  // "angles", "poses"

// The window descriptors of one clip, for each recognizer.
struct ClipDescriptors {
  Eigen::MatrixXd angles, poses;
};
ClipDescriptors describe(const motion::Motion& motion);

// Window descriptors of body-relative joint positions and speeds (the "poses" recognizer's).
Eigen::MatrixXd pose_descriptors(const motion::Motion& motion, const WindowOptions& options = {});

// k nearest neighbours over standardised window descriptors: each window of a clip votes for
// the classes of its k nearest training windows; the clip takes the class with most votes.
class NeighbourClassifier {
 public:
  void fit(const std::vector<Eigen::MatrixXd>& clips, const std::vector<int>& labels, int classes, int k = 7);
  int predict(const Eigen::MatrixXd& clip) const;

 private:
  Eigen::RowVectorXd mean_, scale_;
  Eigen::MatrixXd windows_;  // standardised, one row per training window
  Eigen::VectorXd squared_norms_;
  std::vector<int> labels_;  // per training window
  int classes_ = 0, k_ = 7;
};

struct Verdict {
  std::array<int, kRecognizers> emotion{}, content{};  // class indices per recognizer
};

// Both recognizers for both questions, trained on real clips: emotion (style) over the labels of
// a model's styles, the neutral one included (clips of other styles do not train it: emotion
// -1), content over the data set's content labels (every clip).
class Recognizers {
 public:
  Recognizers(const std::vector<const ClipDescriptors*>& clips, const std::vector<int>& emotions, int emotion_classes,
              const std::vector<int>& contents, int content_classes);
  Verdict judge(const ClipDescriptors& clip) const;

 private:
  ClipClassifier angle_emotion_, angle_content_;
  NeighbourClassifier pose_emotion_, pose_content_;
};

}  // namespace emovae::eval
