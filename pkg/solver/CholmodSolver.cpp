// CHOLMOD behind the LinearSolver seam. The matrix wrapper points at the pattern's arrays and at the value
// array handed to factor(): no copies per iteration.
#include "solver/LinearSolver.hpp"

#include <cholmod.h>

#include <cstring>
#include <stdexcept>

namespace gcd {
namespace {

constexpr int kMetisFrom = 30000;  // unknowns

class CholmodSolver final : public LinearSolver {
 public:
  explicit CholmodSolver(Ordering ordering) : ordering_(ordering) {
    cholmod_start(&common_);
    // Measured on settled disc packings (bench/, one 2-core machine): the simplicial factorisation is 3x
    // faster than the supernodal one at 1,500 discs (flops/nnz(L) ~ 50), the supernodal one with wider
    // supernode amalgamation 2x faster at 26,000 (flops/nnz(L) ~ 200). Switch between them at 120.
    common_.supernodal = CHOLMOD_AUTO;
    common_.supernodal_switch = 120;
    common_.nrelax[0] = 32;
    common_.nrelax[1] = 96;
    common_.nrelax[2] = 192;
    common_.zrelax[0] = 0.95;
    common_.zrelax[1] = 0.4;
    common_.zrelax[2] = 0.2;
    common_.final_ll = 1;  // keep L L' (no conversion to LDL')
    common_.quick_return_if_not_posdef = 1;
    common_.print = 0;
  }
  ~CholmodSolver() override {
    freeWorkspace();
    cholmod_finish(&common_);
  }
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  void analyse(const SparsePattern& p) override {
    freeWorkspace();
    n_ = p.n;
    std::memset(&matrix_, 0, sizeof(matrix_));
    matrix_.nrow = matrix_.ncol = static_cast<size_t>(p.n);
    matrix_.nzmax = static_cast<size_t>(p.nnz());
    matrix_.p = const_cast<int*>(p.colPtr.data());
    matrix_.i = const_cast<int*>(p.rowIdx.data());
    matrix_.x = nullptr;
    matrix_.stype = 1;  // upper triangle stored
    matrix_.itype = CHOLMOD_INT;
    matrix_.xtype = CHOLMOD_PATTERN;
    matrix_.dtype = CHOLMOD_DOUBLE;
    matrix_.sorted = 1;
    matrix_.packed = 1;
    // AMD alone on small systems (the ordering is redone whenever the contact pattern changes, so its cost
    // counts); AMD and METIS on large ones, keeping the one with less fill (30% fewer flops at 26,000 discs).
    common_.nmethods = 1;
    common_.method[0].ordering = CHOLMOD_AMD;
    if (ordering_ == Ordering::Metis) common_.method[0].ordering = CHOLMOD_METIS;
    if (ordering_ == Ordering::NestedDissection) common_.method[0].ordering = CHOLMOD_NESDIS;
    if (ordering_ == Ordering::Auto && p.n >= kMetisFrom) {
      common_.nmethods = 2;
      common_.method[1].ordering = CHOLMOD_METIS;
    }
    factor_ = cholmod_analyze(&matrix_, &common_);
    if (factor_ == nullptr) throw std::runtime_error("CHOLMOD analyse failed");
    rhs_ = cholmod_zeros(static_cast<size_t>(n_), 1, CHOLMOD_REAL, &common_);
  }

  bool factor(const double* values) override {
    matrix_.x = const_cast<double*>(values);
    matrix_.xtype = CHOLMOD_REAL;
    const int ok = cholmod_factorize(&matrix_, factor_, &common_);
    matrix_.xtype = CHOLMOD_PATTERN;
    matrix_.x = nullptr;
    return ok != 0 && common_.status == CHOLMOD_OK && factor_->minor == factor_->n;
  }

  void substitute(const double* b, double* x) override {
    std::memcpy(rhs_->x, b, sizeof(double) * static_cast<size_t>(n_));
    // cholmod_solve2 reuses solution_ and its workspaces between calls: no allocation per iteration.
    cholmod_solve2(CHOLMOD_A, factor_, rhs_, nullptr, &solution_, nullptr, &y_, &e_, &common_);
    std::memcpy(x, solution_->x, sizeof(double) * static_cast<size_t>(n_));
  }

  long factorNnz() const override {
    if (factor_ == nullptr) return 0;
    if (factor_->is_super) {
      long nnz = 0;
      const auto* super = static_cast<const int*>(factor_->super);
      const auto* pi = static_cast<const int*>(factor_->pi);
      for (size_t s = 0; s < factor_->nsuper; ++s) {
        const long ncols = super[s + 1] - super[s];
        const long nrows = pi[s + 1] - pi[s];
        nnz += ncols * nrows - ncols * (ncols - 1) / 2;
      }
      return nnz;
    }
    long nnz = 0;
    const auto* cnt = static_cast<const int*>(factor_->nz);
    for (size_t j = 0; j < factor_->n; ++j) nnz += cnt[j];
    return nnz;
  }

 private:
  void freeWorkspace() {
    if (factor_ != nullptr) cholmod_free_factor(&factor_, &common_);
    if (rhs_ != nullptr) cholmod_free_dense(&rhs_, &common_);
    if (solution_ != nullptr) cholmod_free_dense(&solution_, &common_);
    if (y_ != nullptr) cholmod_free_dense(&y_, &common_);
    if (e_ != nullptr) cholmod_free_dense(&e_, &common_);
  }

  Ordering ordering_;
  cholmod_common common_{};
  cholmod_sparse matrix_{};
  cholmod_factor* factor_ = nullptr;
  cholmod_dense* rhs_ = nullptr;       // (n) right-hand side buffer
  cholmod_dense* solution_ = nullptr;  // (n) solution buffer, reused by cholmod_solve2
  cholmod_dense* y_ = nullptr;         // cholmod_solve2 workspace
  cholmod_dense* e_ = nullptr;         // cholmod_solve2 workspace
  int n_ = 0;
};

}  // namespace

std::unique_ptr<LinearSolver> makeCholmodSolver(Ordering ordering) { return std::make_unique<CholmodSolver>(ordering); }

}  // namespace gcd
