#include "velum/core/linear_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include "velum/core/errors.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace velum {

struct SpdSolver::Impl {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>> cholmod;
  std::vector<Eigen::SparseMatrix<double>::StorageIndex> outer, inner;  ///< pattern of the last analysis
};

SpdSolver::SpdSolver(SolverBackend backend) : impl_(std::make_unique<Impl>()), backend_(backend) {
  if (backend_ == SolverBackend::CholmodSimplicial) {
    impl_->cholmod.setMode(Eigen::CholmodSimplicialLLt);
    backend_ = SolverBackend::Cholmod;  // the same object from here on
  }
}
SpdSolver::~SpdSolver() = default;
SpdSolver::SpdSolver(SpdSolver&&) noexcept = default;
SpdSolver& SpdSolver::operator=(SpdSolver&&) noexcept = default;

void SpdSolver::compute(const Eigen::SparseMatrix<double>& A) {
  n_ = static_cast<int>(A.rows());
  analyzed_ = false;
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

void SpdSolver::refactor(const Eigen::SparseMatrix<double>& A) {
  const auto* o = A.outerIndexPtr();
  const auto* i = A.innerIndexPtr();
  const bool same = analyzed_ && A.isCompressed() && static_cast<int>(A.rows()) == n_ &&
                    impl_->outer.size() == static_cast<size_t>(A.outerSize() + 1) &&
                    impl_->inner.size() == static_cast<size_t>(A.nonZeros()) &&
                    std::equal(impl_->outer.begin(), impl_->outer.end(), o) &&
                    std::equal(impl_->inner.begin(), impl_->inner.end(), i);
  if (!same) {
    n_ = static_cast<int>(A.rows());
    if (backend_ == SolverBackend::Cholmod)
      impl_->cholmod.analyzePattern(A);
    else
      impl_->ldlt.analyzePattern(A);
    analyzed_ = A.isCompressed();
    impl_->outer.assign(o, o + A.outerSize() + 1);
    impl_->inner.assign(i, i + A.nonZeros());
  }
  bool ok = false;
  if (backend_ == SolverBackend::Cholmod) {
    impl_->cholmod.factorize(A);
    ok = impl_->cholmod.info() == Eigen::Success;
  } else {
    impl_->ldlt.factorize(A);
    ok = impl_->ldlt.info() == Eigen::Success;
  }
  if (!ok) throw SolverError("SpdSolver::refactor: factorization failed (matrix not positive definite?)");
}

Eigen::MatrixXd SpdSolver::solve(const Eigen::MatrixXd& B) const {
  Eigen::MatrixXd X = backend_ == SolverBackend::Cholmod ? Eigen::MatrixXd(impl_->cholmod.solve(B))
                                                         : Eigen::MatrixXd(impl_->ldlt.solve(B));
  return X;
}

void use_single_threaded_blas() {
  if (std::getenv("OPENBLAS_NUM_THREADS")) return;
  if (void* f = dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) reinterpret_cast<void (*)(int)>(f)(1);
}

}  // namespace velum
