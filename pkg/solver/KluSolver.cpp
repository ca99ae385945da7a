// KLU behind the LinearSolver seam: sparse LU (Gilbert-Peierls, AMD ordering) of the unsymmetric reduced
// system of non-associated sliding. Symbolic analysis once per pattern; the first numeric factorisation
// pivots, the next ones reuse its pivot sequence (klu_refactor) while the factor stays well conditioned.
// Measured at 1,500 discs (bench/): 5.7 ms per factorisation against 19 ms for klu_factor every time and
// 28 ms for UMFPACK (symmetric strategy), same fill (L + U = 270k, twice the Cholesky factor).
#include "solver/LinearSolver.hpp"

#include <klu.h>

#include <stdexcept>
#include <vector>

namespace gcd {
namespace {

class KluSolver final : public LinearSolver {
 public:
  KluSolver() { klu_defaults(&common_); }
  ~KluSolver() override { release(); }
  KluSolver(const KluSolver&) = delete;
  KluSolver& operator=(const KluSolver&) = delete;

  void analyse(const SparsePattern& p) override {
    if (p.upper) throw std::logic_error("KLU needs the whole pattern");
    release();
    pattern_ = &p;
    colPtr_ = p.colPtr;
    rowIdx_ = p.rowIdx;
    symbolic_ = klu_analyze(p.n, colPtr_.data(), rowIdx_.data(), &common_);
    if (symbolic_ == nullptr) throw std::runtime_error("KLU symbolic analysis failed");
  }

  // The first factorisation of a pattern chooses the pivots; later ones reuse them (klu_refactor, no
  // pivot search) while KLU's pivot-growth estimate stays small, and choose again otherwise.
  bool factor(const double* values) override {
    double* x = const_cast<double*>(values);
    if (numeric_ != nullptr && klu_refactor(colPtr_.data(), rowIdx_.data(), x, symbolic_, numeric_, &common_) &&
        klu_rcond(symbolic_, numeric_, &common_) && common_.rcond > kRefactorRcond) {
      return true;
    }
    if (numeric_ != nullptr) klu_free_numeric(&numeric_, &common_);
    numeric_ = klu_factor(colPtr_.data(), rowIdx_.data(), x, symbolic_, &common_);
    return numeric_ != nullptr && common_.status == KLU_OK;
  }

  void substitute(const double* b, double* x) override {
    const int n = pattern_->n;
    if (x != b) std::copy(b, b + n, x);
    klu_solve(symbolic_, numeric_, n, 1, x, &common_);
  }

  long factorNnz() const override {
    return numeric_ == nullptr ? 0 : static_cast<long>(numeric_->lnz) + numeric_->unz;
  }

 private:
  void release() {
    if (numeric_ != nullptr) klu_free_numeric(&numeric_, &common_);
    if (symbolic_ != nullptr) klu_free_symbolic(&symbolic_, &common_);
  }

  static constexpr double kRefactorRcond = 1e-12;
  klu_common common_;
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  const SparsePattern* pattern_ = nullptr;
  std::vector<int> colPtr_, rowIdx_;  // KLU takes non-const pointers
};

}  // namespace

std::unique_ptr<LinearSolver> makeKluSolver() { return std::make_unique<KluSolver>(); }

}  // namespace gcd
