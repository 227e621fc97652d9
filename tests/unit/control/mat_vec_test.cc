// mat_vec's promise: the fixed-capacity products equal the design library's dynamic-size Eigen
// products bit for bit (the reference's results are then independent of the container types).
#include "amcgen/control/mat_vec.h"

#include <gtest/gtest.h>

#include <random>

namespace amcgen {
namespace {

TEST(MatVec, EqualsEigensDynamicSizeProductToTheLastBit) {
  std::mt19937 rng(9);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const int rows = 1 + trial % 12, cols = 1 + (trial / 12) % 12;
    const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return N(rng); });
    const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(cols, [&] { return N(rng); });
    const Eigen::VectorXd y0 = Eigen::VectorXd::NullaryExpr(rows, [&] { return N(rng); });
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12> Ac = A;
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1> xc = x;
    const Eigen::VectorXd Ax = A * x, mAx = -A * x;
    EXPECT_EQ(Eigen::VectorXd(mat_vec<12>(Ac, xc)), Ax) << rows << "x" << cols;
    EXPECT_EQ(Eigen::VectorXd(mat_vec<12>(Ac, xc, -1.0)), mAx) << rows << "x" << cols;
    Eigen::VectorXd y = y0;
    y += A * x;
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1> yc = y0;
    mat_vec_add(Ac, xc, 1.0, yc);
    EXPECT_EQ(Eigen::VectorXd(yc), y) << rows << "x" << cols;
  }
}

}  // namespace
}  // namespace amcgen
