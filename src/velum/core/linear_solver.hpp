#pragma once
// Sparse symmetric positive (semi-)definite solves behind one interface, so
// the factorization backend (Eigen's simplicial LDLT or CHOLMOD) can change
// without touching the stages.
#include <Eigen/SparseCore>
#include <memory>

namespace velum {

/// Eigen: simplicial LDLT. Cholmod: CHOLMOD, supernodal for large factors
/// (BLAS; multithreaded). CholmodSimplicial: CHOLMOD's simplicial LL^T, no
/// BLAS: faster for small systems, where BLAS threads only wait.
enum class SolverBackend { Eigen, Cholmod, CholmodSimplicial };

/// A factorization of a real sparse symmetric positive-definite matrix, kept
/// so that many right-hand sides can be solved against it.
class SpdSolver {
public:
  explicit SpdSolver(SolverBackend backend = SolverBackend::Eigen);
  ~SpdSolver();
  SpdSolver(SpdSolver&&) noexcept;
  SpdSolver& operator=(SpdSolver&&) noexcept;

  /// Factorizes A (#n by #n, symmetric; only the lower triangle is read).
  /// Throws SolverError when A is not positive definite.
  void compute(const Eigen::SparseMatrix<double>& A);
  /// Same as compute, but keeps the symbolic analysis (fill-reducing
  /// ordering) of the previous call when A has the same sparsity pattern:
  /// for a sequence of matrices of one pattern (Newton iterations).
  void refactor(const Eigen::SparseMatrix<double>& A);
  /// Solves A X = B for X (#n by k).
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;
  int size() const { return n_; }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SolverBackend backend_;
  int n_ = 0;
  bool analyzed_ = false;
};

/// One thread for OpenBLAS when it is the process's BLAS (CHOLMOD's dense
/// fronts run on it), unless OPENBLAS_NUM_THREADS is set. Its idle threads
/// spin with sched_yield between calls (20-40% of the samples of an anchor
/// search), and the last bits of its results depend on the thread count, so
/// with one thread a design does not depend on the machine's cores. For
/// the executables (the command line, the Python module) to call once at
/// start; OPENBLAS_NUM_THREADS itself is read when the library loads.
void use_single_threaded_blas();

}  // namespace velum
