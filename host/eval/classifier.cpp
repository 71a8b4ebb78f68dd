#include "host/eval/classifier.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace emovae::eval {

Eigen::MatrixXd window_descriptors(const std::vector<float>& features, size_t frames, size_t dims,
                                   const WindowOptions& o) {
  if (frames == 0) throw std::invalid_argument("a clip without frames has no windows");
  const size_t window = std::min<size_t>(o.window, frames);
  std::vector<size_t> starts;
  for (size_t s = 0; s + window <= frames; s += o.stride) starts.push_back(s);
  Eigen::MatrixXd out(starts.size(), 3 * dims);
  Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> f(features.data(), frames, dims);
  for (size_t w = 0; w < starts.size(); ++w) {
    Eigen::MatrixXd block = f.middleRows(starts[w], window).cast<double>();
    Eigen::RowVectorXd mean = block.colwise().mean();
    Eigen::RowVectorXd sd = ((block.rowwise() - mean).array().square().colwise().mean()).sqrt();
    Eigen::RowVectorXd speed = Eigen::RowVectorXd::Zero(dims);
    if (window > 1)
      speed = (block.bottomRows(window - 1) - block.topRows(window - 1)).cwiseAbs().colwise().mean();
    out.row(w) << mean, sd, speed;
  }
  return out;
}

Eigen::MatrixXd ClipClassifier::logits(const Eigen::MatrixXd& windows) const {
  Eigen::MatrixXd x = (windows.rowwise() - mean_).array().rowwise() / scale_.array();
  return (x * weights_.topRows(x.cols())).rowwise() + weights_.row(x.cols());
}

namespace {
Eigen::MatrixXd softmax_rows(Eigen::MatrixXd z) {
  for (Eigen::Index r = 0; r < z.rows(); ++r) {
    z.row(r).array() -= z.row(r).maxCoeff();
    z.row(r) = z.row(r).array().exp();
    z.row(r) /= z.row(r).sum();
  }
  return z;
}
}  // namespace

void ClipClassifier::fit(const std::vector<Eigen::MatrixXd>& clips, const std::vector<int>& labels, int classes,
                         double l2, int iterations) {
  if (clips.empty() || clips.size() != labels.size()) throw std::invalid_argument("fit: one label per clip is needed");
  Eigen::Index rows = 0;
  for (const auto& c : clips) rows += c.rows();
  const Eigen::Index dims = clips[0].cols();
  Eigen::MatrixXd x(rows, dims), y = Eigen::MatrixXd::Zero(rows, classes);
  Eigen::VectorXd weight(rows);  // each clip weighs the same, however many windows it has
  Eigen::Index at = 0;
  for (size_t c = 0; c < clips.size(); ++c) {
    x.middleRows(at, clips[c].rows()) = clips[c];
    for (Eigen::Index r = 0; r < clips[c].rows(); ++r) {
      y(at + r, labels[c]) = 1;
      weight(at + r) = 1.0 / double(clips[c].rows() * clips.size());
    }
    at += clips[c].rows();
  }
  mean_ = x.colwise().mean();
  scale_ = ((x.rowwise() - mean_).array().square().colwise().mean()).sqrt().max(1e-6);
  Eigen::MatrixXd xs(rows, dims + 1);
  xs.leftCols(dims) = (x.rowwise() - mean_).array().rowwise() / scale_.array();
  xs.col(dims).setOnes();
  weights_ = Eigen::MatrixXd::Zero(dims + 1, classes);
  Eigen::MatrixXd m = weights_, v = weights_;
  const double lr = 0.05, b1 = 0.9, b2 = 0.999;
  for (int t = 1; t <= iterations; ++t) {
    Eigen::MatrixXd p = softmax_rows(xs * weights_);
    Eigen::MatrixXd grad = xs.transpose() * ((p - y).array().colwise() * weight.array()).matrix();
    grad.topRows(dims) += l2 * weights_.topRows(dims);
    m = b1 * m + (1 - b1) * grad;
    v = b2 * v + (1 - b2) * grad.cwiseAbs2();
    weights_ -= lr * ((m / (1 - std::pow(b1, t))).array() / ((v / (1 - std::pow(b2, t))).array().sqrt() + 1e-8)).matrix();
  }
}

Eigen::VectorXd ClipClassifier::probabilities(const Eigen::MatrixXd& clip) const {
  return softmax_rows(logits(clip)).colwise().mean().transpose();
}

int ClipClassifier::predict(const Eigen::MatrixXd& clip) const {
  Eigen::Index best;
  probabilities(clip).maxCoeff(&best);
  return int(best);
}

}  // namespace emovae::eval
