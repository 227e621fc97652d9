#pragma once
// Eigen's dense decompositions, compiled once for the library instead of once per file.
//
// Eigen is header-only: every translation unit that calls A.eigenvalues() or builds a JacobiSVD
// instantiates and optimises the whole decomposition (Hessenberg reduction, Francis QR steps,
// Householder blocks, the GEMM/GEMV kernels they call) again. Measured with GCC 12 at -O2, one call
// of A.eigenvalues() costs a file about 15 s of compile time, a JacobiSVD about 10 s; 22 files use
// the former and 17 the latter. The explicit instantiation declarations below ("extern template")
// tell every file that includes this header that these members are compiled elsewhere, namely in
// eigen_instances.cc, so the file only parses the headers and emits calls.
//
// The build force-includes this header in every target (the precompiled header of
// cmake/Precompiled.cmake); no source needs to include it. Without it a file compiles as before,
// only slower: an implicit instantiation and an explicit one of the same member are the same code
// (same compiler, same flags), so the results do not depend on which one the linker keeps.
//
// Only members that are not inline are affected: the out-of-class computational kernels
// (compute, computeInPlace, reduceToTriangularForm, ...). The member templates compute<InputType>
// are declared for InputType = the plain matrix type, which is what the constructors and
// MatrixBase::eigenvalues(), inverse(), partialPivLu() pass; other input types (expressions) are
// instantiated in place as before.
#include <Eigen/Dense>

// Declares (X = extern) or defines (X = empty) the instantiations: declared here, defined in
// eigen_instances.cc (a definition may follow a declaration in the same file).
#define AMCGEN_EIGEN_INSTANCES(X)                                                                              \
  X template class Eigen::EigenSolver<Eigen::MatrixXd>;                                                        \
  X template Eigen::EigenSolver<Eigen::MatrixXd>& Eigen::EigenSolver<Eigen::MatrixXd>::compute(               \
      const Eigen::EigenBase<Eigen::MatrixXd>&, bool);                                                         \
  X template class Eigen::ComplexEigenSolver<Eigen::MatrixXcd>;                                                \
  X template Eigen::ComplexEigenSolver<Eigen::MatrixXcd>& Eigen::ComplexEigenSolver<Eigen::MatrixXcd>::compute( \
      const Eigen::EigenBase<Eigen::MatrixXcd>&, bool);                                                        \
  X template class Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>;                                             \
  X template Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>&                                                   \
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>::compute(const Eigen::EigenBase<Eigen::MatrixXd>&, int);      \
  X template class Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>;                                            \
  X template Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>&                                                  \
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>::compute(const Eigen::EigenBase<Eigen::MatrixXcd>&, int);    \
  X template class Eigen::RealSchur<Eigen::MatrixXd>;                                                          \
  X template Eigen::RealSchur<Eigen::MatrixXd>& Eigen::RealSchur<Eigen::MatrixXd>::compute(                   \
      const Eigen::EigenBase<Eigen::MatrixXd>&, bool);                                                         \
  X template class Eigen::ComplexSchur<Eigen::MatrixXd>;                                                       \
  X template Eigen::ComplexSchur<Eigen::MatrixXd>& Eigen::ComplexSchur<Eigen::MatrixXd>::compute(             \
      const Eigen::EigenBase<Eigen::MatrixXd>&, bool);                                                         \
  X template class Eigen::ComplexSchur<Eigen::MatrixXcd>;                                                      \
  X template Eigen::ComplexSchur<Eigen::MatrixXcd>& Eigen::ComplexSchur<Eigen::MatrixXcd>::compute(           \
      const Eigen::EigenBase<Eigen::MatrixXcd>&, bool);                                                        \
  X template class Eigen::HessenbergDecomposition<Eigen::MatrixXd>;                                            \
  X template class Eigen::JacobiSVD<Eigen::MatrixXd>;                                                          \
  X template class Eigen::JacobiSVD<Eigen::MatrixXcd>;                                                         \
  X template class Eigen::HouseholderQR<Eigen::MatrixXd>;                                                      \
  X template class Eigen::ColPivHouseholderQR<Eigen::MatrixXd>;                                                \
  X template Eigen::ColPivHouseholderQR<Eigen::MatrixXd>& Eigen::ColPivHouseholderQR<Eigen::MatrixXd>::compute( \
      const Eigen::EigenBase<Eigen::MatrixXd>&);                                                               \
  X template class Eigen::PartialPivLU<Eigen::MatrixXd>;                                                       \
  X template class Eigen::PartialPivLU<Eigen::MatrixXcd>;                                                      \
  X template class Eigen::FullPivLU<Eigen::MatrixXd>;                                                          \
  X template class Eigen::LLT<Eigen::MatrixXd>;                                                                \
  X template Eigen::LLT<Eigen::MatrixXd>& Eigen::LLT<Eigen::MatrixXd>::compute(const Eigen::EigenBase<Eigen::MatrixXd>&);

AMCGEN_EIGEN_INSTANCES(extern)
