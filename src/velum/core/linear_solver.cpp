#include "velum/core/linear_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include "velum/core/errors.hpp"

namespace velum {

struct SpdSolver::Impl {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>> cholmod;
};

SpdSolver::SpdSolver(SolverBackend backend) : impl_(std::make_unique<Impl>()), backend_(backend) {}
SpdSolver::~SpdSolver() = default;
SpdSolver::SpdSolver(SpdSolver&&) noexcept = default;
SpdSolver& SpdSolver::operator=(SpdSolver&&) noexcept = default;

void SpdSolver::compute(const Eigen::SparseMatrix<double>& A) {
  n_ = static_cast<int>(A.rows());
  if (backend_ == SolverBackend::Cholmod) {
    impl_->cholmod.compute(A);
    if (impl_->cholmod.info() != Eigen::Success)
      throw SolverError("SpdSolver::compute: CHOLMOD factorization failed (matrix not positive definite?)");
  } else {
    impl_->ldlt.compute(A);
    if (impl_->ldlt.info() != Eigen::Success)
      throw SolverError("SpdSolver::compute: LDLT factorization failed (matrix singular?)");
  }
}

Eigen::MatrixXd SpdSolver::solve(const Eigen::MatrixXd& B) const {
  Eigen::MatrixXd X = backend_ == SolverBackend::Cholmod ? Eigen::MatrixXd(impl_->cholmod.solve(B))
                                                         : Eigen::MatrixXd(impl_->ldlt.solve(B));
  return X;
}

}  // namespace velum
