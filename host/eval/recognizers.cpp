#include "host/eval/recognizers.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "host/motion/features.h"
#include "host/motion/kinematics.h"

namespace emovae::eval {

const char* recognizer_name(int recognizer) { return recognizer == 0 ? "angles" : "poses"; }

namespace {

int joint_named(const motion::Skeleton& s, const std::string& name) {
  for (size_t j = 0; j < s.joints.size(); ++j)
    if (s.joints[j].name == name || s.joints[j].name.ends_with("_" + name)) return int(j);
  return -1;
}

}  // namespace

Eigen::MatrixXd pose_descriptors(const motion::Motion& m, const WindowOptions& o) {
  if (m.frame_count == 0) throw std::invalid_argument("a clip without frames has no windows");
  const motion::Skeleton& s = m.skeleton;
  const size_t joints = s.joints.size();
  // Origin at the hips; heading from the right hip to the left one (the data set's skeleton),
  // else the world's axes.
  const int hips = std::max(0, joint_named(s, "Hips"));
  const int left = joint_named(s, "UpperLeg_L"), right = joint_named(s, "UpperLeg_R");
  Eigen::MatrixXd positions(m.frame_count, 3 * joints);
  for (size_t f = 0; f < m.frame_count; ++f) {
    const motion::Pose pose = motion::forward_kinematics(s, m.frame(f));
    double c = 1, sn = 0;  // rotation about the vertical axis that makes the hip line point along +X
    if (left >= 0 && right >= 0) {
      const glm::dvec3 d = pose.joints[left] - pose.joints[right];
      const double len = std::hypot(d.x, d.z);
      if (len > 1e-9) {
        c = d.x / len;
        sn = d.z / len;
      }
    }
    const glm::dvec3 origin = pose.joints[hips];
    for (size_t j = 0; j < joints; ++j) {
      const glm::dvec3 p = pose.joints[j] - origin;
      positions(f, 3 * j) = c * p.x + sn * p.z;
      positions(f, 3 * j + 1) = p.y;
      positions(f, 3 * j + 2) = -sn * p.x + c * p.z;
    }
  }
  const size_t window = std::min<size_t>(o.window, m.frame_count);
  std::vector<size_t> starts;
  for (size_t st = 0; st + window <= m.frame_count; st += o.stride) starts.push_back(st);
  Eigen::MatrixXd out(starts.size(), 7 * joints);
  for (size_t w = 0; w < starts.size(); ++w) {
    const Eigen::MatrixXd block = positions.middleRows(starts[w], window);
    const Eigen::RowVectorXd mean = block.colwise().mean();
    const Eigen::RowVectorXd spread = ((block.rowwise() - mean).array().square().colwise().mean()).sqrt();
    Eigen::RowVectorXd speed = Eigen::RowVectorXd::Zero(joints);
    for (size_t f = 1; f < window; ++f)
      for (size_t j = 0; j < joints; ++j)
        speed(j) += (block.row(f).segment(3 * j, 3) - block.row(f - 1).segment(3 * j, 3)).norm() / double(window - 1);
    out.row(w) << mean, spread, speed;
  }
  return out;
}

ClipDescriptors describe(const motion::Motion& m) {
  const auto layout = motion::feature_layout(m.skeleton);
  return {window_descriptors(motion::motion_features(m, layout), m.frame_count, layout.feature_count()),
          pose_descriptors(m)};
}

void NeighbourClassifier::fit(const std::vector<Eigen::MatrixXd>& clips, const std::vector<int>& labels, int classes,
                              int k) {
  if (clips.empty() || clips.size() != labels.size()) throw std::invalid_argument("fit: one label per clip is needed");
  Eigen::Index rows = 0;
  for (const auto& c : clips) rows += c.rows();
  windows_.resize(rows, clips[0].cols());
  labels_.clear();
  Eigen::Index at = 0;
  for (size_t c = 0; c < clips.size(); ++c) {
    windows_.middleRows(at, clips[c].rows()) = clips[c];
    labels_.insert(labels_.end(), size_t(clips[c].rows()), labels[c]);
    at += clips[c].rows();
  }
  mean_ = windows_.colwise().mean();
  scale_ = ((windows_.rowwise() - mean_).array().square().colwise().mean()).sqrt().max(1e-6);
  windows_ = ((windows_.rowwise() - mean_).array().rowwise() / scale_.array()).matrix();
  squared_norms_ = windows_.rowwise().squaredNorm();
  classes_ = classes;
  k_ = std::max(1, std::min<int>(k, int(rows)));
}

int NeighbourClassifier::predict(const Eigen::MatrixXd& clip) const {
  const Eigen::MatrixXd x = ((clip.rowwise() - mean_).array().rowwise() / scale_.array()).matrix();
  // |x - w|^2 = |x|^2 - 2 x.w + |w|^2; |x|^2 does not change the order of one window's neighbours.
  const Eigen::MatrixXd distances = (-2.0 * x * windows_.transpose()).rowwise() + squared_norms_.transpose();
  std::vector<double> votes(classes_, 0.0);
  std::vector<Eigen::Index> order(windows_.rows());
  for (Eigen::Index w = 0; w < x.rows(); ++w) {
    for (Eigen::Index i = 0; i < Eigen::Index(order.size()); ++i) order[i] = i;
    std::partial_sort(order.begin(), order.begin() + k_, order.end(), [&](Eigen::Index a, Eigen::Index b) {
      return distances(w, a) < distances(w, b) || (distances(w, a) == distances(w, b) && a < b);
    });
    for (int n = 0; n < k_; ++n) votes[labels_[order[n]]] += 1.0;
  }
  return int(std::max_element(votes.begin(), votes.end()) - votes.begin());
}

Recognizers::Recognizers(const std::vector<const ClipDescriptors*>& clips, const std::vector<int>& emotions,
                         int emotion_classes, const std::vector<int>& contents, int content_classes) {
  std::vector<Eigen::MatrixXd> angle_e, pose_e, angle_c, pose_c;
  std::vector<int> emotion_labels;
  for (size_t i = 0; i < clips.size(); ++i) {
    if (emotions[i] >= 0) {
      angle_e.push_back(clips[i]->angles);
      pose_e.push_back(clips[i]->poses);
      emotion_labels.push_back(emotions[i]);
    }
    angle_c.push_back(clips[i]->angles);
    pose_c.push_back(clips[i]->poses);
  }
  angle_emotion_.fit(angle_e, emotion_labels, emotion_classes);
  pose_emotion_.fit(pose_e, emotion_labels, emotion_classes);
  angle_content_.fit(angle_c, contents, content_classes);
  pose_content_.fit(pose_c, contents, content_classes);
}

Verdict Recognizers::judge(const ClipDescriptors& clip) const {
  Verdict v;
  v.emotion = {angle_emotion_.predict(clip.angles), pose_emotion_.predict(clip.poses)};
  v.content = {angle_content_.predict(clip.angles), pose_content_.predict(clip.poses)};
  return v;
}

}  // namespace emovae::eval
