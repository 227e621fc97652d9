#pragma once
// Matrix-vector products of the flight code in one fixed summation order.
//
//   mat_vec(A, x)_i = (((0 + A_i0 x_0) + A_i1 x_1) + ...) + A_i,n-1 x_n-1,
//
// in increasing column order from +0. That is the order of Eigen's column-major matrix-vector kernel
// (general_matrix_vector_product, which the design library's dynamic-size products use), so the
// fixed-capacity reference reproduces the design-time products bit for bit, and generated C loops
// written in the same order reproduce the reference. No heap: the result has the capacity MaxRows.
#include <Eigen/Dense>

namespace amcgen {

/// alpha A x + y, accumulated as above (the kernel's y_i = c_i alpha + y_i).
template <class Mat, class X, class Y>
void mat_vec_add(const Eigen::MatrixBase<Mat>& A, const Eigen::MatrixBase<X>& x, double alpha,
                 Eigen::MatrixBase<Y>& y) {
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    double c = 0.0;
    for (Eigen::Index j = 0; j < A.cols(); ++j) c += A(i, j) * x(j);
    y(i) = c * alpha + y(i);
  }
}

/// A x (A.rows() <= MaxRows).
template <int MaxRows, class Mat, class X>
Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxRows, 1> mat_vec(const Eigen::MatrixBase<Mat>& A,
                                                               const Eigen::MatrixBase<X>& x, double alpha = 1.0) {
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxRows, 1> y = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxRows, 1>::Zero(A.rows());
  mat_vec_add(A, x, alpha, y);
  return y;
}

}  // namespace amcgen
