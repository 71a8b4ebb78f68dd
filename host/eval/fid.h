#pragma once
// The Fréchet distance between two sets of points (rows), as FID uses it in an evaluator's
// latent space: |mu_x - mu_y|^2 + Tr(S_x + S_y - 2 (S_x S_y)^(1/2)).
#include <Eigen/Core>

namespace emovae::eval {

struct Gaussian {
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;  // biased (divides by n), as in the usual FID code
};

// Rows of `points` (n x d, row-major floats) as a Gaussian. Needs n >= 1.
Gaussian fit_gaussian(const float* points, size_t rows, size_t dims);

// Tr((S_x S_y)^(1/2)) is computed as Tr((A S_y A)^(1/2)) with A = S_x^(1/2): both square roots
// are of symmetric positive semi-definite matrices, taken through a symmetric eigen
// decomposition with negative round-off eigenvalues clamped to zero, so near-singular
// covariances (a clip that hardly moves) give a finite, non-negative answer.
double frechet_distance(const Gaussian& x, const Gaussian& y);

}  // namespace emovae::eval
