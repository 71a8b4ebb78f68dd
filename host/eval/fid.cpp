#include "host/eval/fid.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <stdexcept>

namespace emovae::eval {

Gaussian fit_gaussian(const float* points, size_t rows, size_t dims) {
  if (rows == 0) throw std::invalid_argument("a Gaussian needs at least one point");
  Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> p(points, rows, dims);
  Eigen::MatrixXd x = p.cast<double>();
  Gaussian g;
  g.mean = x.colwise().mean().transpose();
  Eigen::MatrixXd centered = x.rowwise() - g.mean.transpose();
  g.covariance = centered.transpose() * centered / double(rows);
  return g;
}

namespace {
Eigen::MatrixXd symmetric_sqrt(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig((m + m.transpose()) / 2);
  Eigen::VectorXd roots = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return eig.eigenvectors() * roots.asDiagonal() * eig.eigenvectors().transpose();
}
}  // namespace

double frechet_distance(const Gaussian& x, const Gaussian& y) {
  if (x.mean.size() != y.mean.size()) throw std::invalid_argument("frechet_distance: the sets have other dimensions");
  Eigen::MatrixXd a = symmetric_sqrt(x.covariance);
  Eigen::MatrixXd inner = a * y.covariance * a;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig((inner + inner.transpose()) / 2, Eigen::EigenvaluesOnly);
  const double trace_sqrt = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().sum();
  const double distance =
      (x.mean - y.mean).squaredNorm() + x.covariance.trace() + y.covariance.trace() - 2.0 * trace_sqrt;
  return std::max(0.0, distance);  // round-off can leave -1e-17 for identical sets
}

}  // namespace emovae::eval
