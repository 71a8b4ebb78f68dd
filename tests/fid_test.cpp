// FID against closed forms.
#include <gtest/gtest.h>

#include <random>

#include "host/eval/fid.h"

namespace emovae::eval {
namespace {

std::vector<float> gaussian_points(size_t n, std::vector<double> mean, std::vector<double> sd, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<float> p;
  for (size_t i = 0; i < n; ++i)
    for (size_t d = 0; d < mean.size(); ++d) p.push_back(float(mean[d] + sd[d] * normal(rng)));
  return p;
}

TEST(FidTest, IdenticalSetsAreZero) {
  auto p = gaussian_points(500, {0, 1, 2}, {1, 2, 0.5}, 1);
  auto g = fit_gaussian(p.data(), 500, 3);
  EXPECT_NEAR(frechet_distance(g, g), 0.0, 1e-10);
}

TEST(FidTest, APureMeanShiftIsTheSquaredShift) {
  auto p = gaussian_points(400, {0, 0, 0}, {1, 2, 3}, 2);
  auto q = p;
  for (size_t i = 0; i < q.size(); i += 3) q[i] += 1.5f, q[i + 1] -= 2.0f;
  auto a = fit_gaussian(p.data(), 400, 3), b = fit_gaussian(q.data(), 400, 3);
  // The covariances are equal up to float rounding of the shifted points (~1e-7 relative).
  EXPECT_NEAR(frechet_distance(a, b), 1.5 * 1.5 + 2.0 * 2.0, 1e-5);
}

TEST(FidTest, DiagonalCovariancesGiveTheSumOfSquaredRootDifferences) {
  Gaussian a{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 1, 0.25).asDiagonal()};
  Gaussian b{Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 9, 0.25).asDiagonal()};
  // 1 + (2-1)^2 + (1-3)^2 + 0
  EXPECT_NEAR(frechet_distance(a, b), 1.0 + 1.0 + 4.0, 1e-12);
}

TEST(FidTest, IsSymmetricAndSafeForSingularCovariances) {
  auto p = gaussian_points(300, {0, 1, 2}, {1, 0.3, 2}, 3), q = gaussian_points(200, {1, 1, 0}, {0.5, 2, 1}, 4);
  auto a = fit_gaussian(p.data(), 300, 3), b = fit_gaussian(q.data(), 200, 3);
  EXPECT_NEAR(frechet_distance(a, b), frechet_distance(b, a), 1e-9 * frechet_distance(a, b));
  // A clip that does not move (one point repeated): rank-0 covariance, a finite distance:
  // |mu_a - x|^2 + Tr(S_a).
  std::vector<float> still(30, 0.5f);
  auto s = fit_gaussian(still.data(), 10, 3);
  double d = frechet_distance(a, s);
  EXPECT_TRUE(std::isfinite(d));
  EXPECT_NEAR(d, (a.mean - s.mean).squaredNorm() + a.covariance.trace(), 1e-9);
  // A rank-1 covariance (points on a line).
  std::vector<float> line;
  for (int i = 0; i < 50; ++i) line.insert(line.end(), {float(i), float(2 * i), 0.0f});
  auto l = fit_gaussian(line.data(), 50, 3);
  EXPECT_TRUE(std::isfinite(frechet_distance(l, a)));
  EXPECT_NEAR(frechet_distance(l, l), 0.0, 1e-9 * l.covariance.trace());
}

}  // namespace
}  // namespace emovae::eval
