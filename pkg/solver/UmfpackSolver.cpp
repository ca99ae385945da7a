// UMFPACK behind the LinearSolver seam: the LU of the unsymmetric reduced system K = H + sum B' (Psi D Phi' +
// rho I)^{-1} B of non-associated sliding (paper 4.1, eqs. 45-46, 55-56, in the force form of LcpProblem.hpp)
// (SolverSettings::forceFormLu = Umfpack, for comparison with the default supernodal LU). Multifrontal with
// BLAS: at 3,000 spheres 0.67 s per factorisation with METIS against 9.2 s for KLU. Symbolic analysis once per
// pattern, numeric LU per iteration.
#include "solver/LinearSolver.hpp"

#include <umfpack.h>

#include <stdexcept>
#include <vector>

namespace gcd {
namespace {

class UmfpackSolver final : public LinearSolver {
 public:
  // The pattern of K is symmetric (only its values are not): the symmetric strategy orders A + A' with AMD
  // and prefers diagonal pivots, which keeps the fill near that of the Cholesky factor.
  explicit UmfpackSolver(bool metis) {
    umfpack_di_defaults(control_);
    control_[UMFPACK_STRATEGY] = UMFPACK_STRATEGY_SYMMETRIC;
    if (metis) control_[UMFPACK_ORDERING] = UMFPACK_ORDERING_METIS;
    control_[UMFPACK_IRSTEP] = 0;  // the interior-point loop refines against the unregularised system itself
  }
  ~UmfpackSolver() override { release(); }
  UmfpackSolver(const UmfpackSolver&) = delete;
  UmfpackSolver& operator=(const UmfpackSolver&) = delete;

  void analyse(const SparsePattern& p) override {
    if (p.upper) throw std::logic_error("UMFPACK needs the whole pattern");
    release();
    pattern_ = &p;
    if (umfpack_di_symbolic(p.n, p.n, p.colPtr.data(), p.rowIdx.data(), nullptr, &symbolic_, control_, info_) !=
        UMFPACK_OK)
      throw std::runtime_error("UMFPACK symbolic analysis failed");
  }

  bool factor(const double* values) override {
    values_ = values;
    if (numeric_ != nullptr) umfpack_di_free_numeric(&numeric_);
    const int status = umfpack_di_numeric(pattern_->colPtr.data(), pattern_->rowIdx.data(), values, symbolic_,
                                          &numeric_, control_, info_);
    return status == UMFPACK_OK;
  }

  void substitute(const double* b, double* x) override {
    // UMFPACK needs distinct input and output arrays.
    rhs_.assign(b, b + pattern_->n);
    umfpack_di_solve(UMFPACK_A, pattern_->colPtr.data(), pattern_->rowIdx.data(), values_, x, rhs_.data(),
                     numeric_, control_, info_);
  }

  long factorNnz() const override {
    if (numeric_ == nullptr) return 0;
    int lnz = 0, unz = 0, nrow = 0, ncol = 0, nzud = 0;
    umfpack_di_get_lunz(&lnz, &unz, &nrow, &ncol, &nzud, numeric_);
    return static_cast<long>(lnz) + unz;
  }

 private:
  void release() {
    if (numeric_ != nullptr) umfpack_di_free_numeric(&numeric_);
    if (symbolic_ != nullptr) umfpack_di_free_symbolic(&symbolic_);
  }

  double control_[UMFPACK_CONTROL];
  double info_[UMFPACK_INFO];
  void* symbolic_ = nullptr;
  void* numeric_ = nullptr;
  const SparsePattern* pattern_ = nullptr;
  const double* values_ = nullptr;
  std::vector<double> rhs_;  // (n) copy of the right-hand side
};

}  // namespace

std::unique_ptr<LinearSolver> makeUmfpackSolver(bool metis) { return std::make_unique<UmfpackSolver>(metis); }

}  // namespace gcd
