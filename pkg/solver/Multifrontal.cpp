// Multifrontal supernodal factorisations on CHOLMOD's supernodal symbolic analysis (fill-reducing ordering,
// supernodes, elimination tree), numeric work of our own:
//
// - the LU without pivoting of the force form's reduced matrix K = H + sum_b B_b' (W_b + rho I)^{-1} B_b
//   (LcpKkt): its pattern is symmetric (a block couples the same unknowns on both sides), only its values are
//   not, so the unpivoted LU has the Cholesky factor's structure, L below and U = the same pattern
//   transposed. It relies on K's diagonal (the mass term M / dt^2 and each contact's positive weights): a
//   pivot smaller than kPivotFloor times its column's largest entry fails the factorisation, and that one is
//   taken by KLU (partial pivoting) instead, as are all later ones of the same pattern;
// - the Cholesky factorisation L L' of the conic programs' K (ConicKkt, ConicCholesky::Multifrontal), the
//   same code on the fronts' lower triangles.
//
// Each supernode's frontal matrix (its columns and rows: K's entries plus its children's update matrices,
// which wait on a stack) has its pivot columns factorised in panels, the panel's diagonal block by loops and
// the rest by BLAS (two triangular solves and one product, or one triangular solve and one symmetric rank-k
// update, for the update passed to the parent): the BLAS-3 work that KLU (sparse left-looking, no dense
// kernels) and UMFPACK (unsymmetric fronts) do not get on this structure, and which CHOLMOD's left-looking
// supernodal Cholesky does in many small calls on 2D contact graphs. The solves are BLAS-2 per supernode.
#include "solver/CholmodSettings.hpp"
#include "solver/LinearSolver.hpp"
#include "util/TwoThreads.hpp"

#include <Eigen/Core>
#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

// The Fortran BLAS that CHOLMOD calls (OpenBLAS here).
extern "C" {
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* b, const int* ldb, const double* beta, double* c,
            const int* ldc);
void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m, const int* n,
            const double* alpha, const double* a, const int* lda, double* b, const int* ldb);
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha, const double* a,
            const int* lda, const double* beta, double* c, const int* ldc);
// OpenBLAS's thread count, when the BLAS is OpenBLAS (weak: absent from other BLAS).
void openblas_set_num_threads(int threads) __attribute__((weak));
int openblas_get_num_threads() __attribute__((weak));
}

namespace gcd {
namespace {

// v sized n in the storage v has when it fits, else in new storage a quarter larger than n. From step to
// step a contact pattern's factor changes size by a few per cent; storage mapped afresh costs a page fault
// per 4 kB page at its first touch (≈ 8 µs each on this project's virtual machine: 0.13 s for the 65 MB
// factor of 26,000 discs). The entries kept are not cleared: every buffer sized here (the factor, the fronts,
// the update stack) is written before it is read (a front is cleared node by node in factorNodes), and
// clearing the 360 MB factor of 100,000 discs at every analysis cost ≈ 0.1 s.
void assignKeepingStorage(std::vector<double>& v, size_t n) {
  if (n > v.capacity()) {
    std::vector<double>().swap(v);  // the old storage freed first
    v.reserve(n + n / 4);
  }
  v.resize(n);
}

constexpr double kPivotFloor = 1e-12;  // relative to the largest entry of the pivot's column in the front
constexpr int kPanel = 32;             // columns per panel of a front's partial factorisation
// Factorisation work below which one thread takes the factorisation and the substitutions. Since the second
// thread is kept waiting between tasks (util/TwoThreads.hpp) the split pays from about a million flops (its
// substitutions; the factorisations themselves gain little below ~10^7: two threads' small BLAS calls at
// once run at about half speed each on this machine): gcd-bench, warm steps, five pairs alternated, 1,500
// discs (1.4e7 flops) 25.2 -> 23.5 ms per step (median), its substitutions 5.5 -> 3.5 ms; 1,000 discs 15.0 ->
// 14.2 ms. With a thread started per task the split paid only from 2e7 flops.
constexpr double kParallelFlops = 1e6;
constexpr int kSplitDepth = 8;          // subtrees split at most this often to balance the two threads

// OpenBLAS's own threads kept out for the duration of a factorisation: this code makes many small
// BLAS calls, which a threaded BLAS slows down, and runs its own two threads (measured on the stored
// 26,000-disc step with OpenBLAS at two threads: 19 s per solve with gcd's two threads against 3.3 s with
// OpenBLAS held to one; 5.6 against 4.0 s with one thread of gcd's).
class SerialBlas {
 public:
  SerialBlas() {
    if (openblas_get_num_threads != nullptr && openblas_set_num_threads != nullptr) {
      saved_ = openblas_get_num_threads();
      if (saved_ > 1) openblas_set_num_threads(1);
    }
  }
  ~SerialBlas() {
    if (saved_ > 1) openblas_set_num_threads(saved_);
  }
  SerialBlas(const SerialBlas&) = delete;
  SerialBlas& operator=(const SerialBlas&) = delete;

 private:
  int saved_ = 0;
};

using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;
using ColumnBlock = Eigen::Map<const Matrix, 0, Eigen::OuterStride<>>;  // column-major, leading dimension given

class Multifrontal final : public LinearSolver {
 public:
  /// symmetric: the Cholesky factorisation L L' of a symmetric positive definite matrix given by its upper
  /// triangle; else the unpivoted LU of a matrix given whole, whose pattern is symmetric.
  Multifrontal(Ordering ordering, bool symmetric, int threads, bool reuseOrdering, double zeroFraction)
      : ordering_(ordering), symmetric_(symmetric), threads_(threads), reuseOrdering_(reuseOrdering),
        zeroFraction_(zeroFraction) {
    cholmod_start(&common_);
  }
  ~Multifrontal() override { cholmod_finish(&common_); }
  Multifrontal(const Multifrontal&) = delete;
  Multifrontal& operator=(const Multifrontal&) = delete;

  void analyse(const SparsePattern& p) override {
    if (p.upper != symmetric_)
      throw std::logic_error(symmetric_ ? "the multifrontal Cholesky needs the upper triangle"
                                        : "the supernodal LU needs the whole pattern");
    pattern_ = &p;
    n_ = p.n;
    fallback_.reset();
    useFallback_ = false;
    if (n_ == 0) {  // nothing to factorise (no CHOLMOD analysis of an empty matrix)
      super_.assign(1, 0);
      pi_.assign(1, 0);
      lu_.clear();
      parallel_ = false;
      for (auto& nodes : phaseNodes_) nodes.clear();
      return;
    }
    symbolic(p);
    entries(p);
  }

  bool factor(const double* values) override {
    if (n_ == 0) return true;
    if (symmetric_) return numeric(values);  // false: not numerically positive definite
    if (!useFallback_ && numeric(values)) return true;
    // A pivot below the floor: KLU from now on for this pattern (its pivots are chosen, not assumed).
    if (!fallback_) {
      fallback_ = makeKluSolver();
      fallback_->analyse(*pattern_);
    }
    useFallback_ = true;
    return fallback_->factor(values);
  }

  bool orderingKept() const override { return orderings_.lastKept(); }

  long factorNnz() const override {
    if (useFallback_) return fallback_->factorNnz();
    return static_cast<long>(lu_.size());
  }

 protected:
  void substitute(const double* b, double* x) override {
    if (useFallback_) {
      fallback_->solve(b, x);
      return;
    }
    for (int k = 0; k < n_; ++k) t_[k] = b[perm_[k]];
    if (!parallel_) {
      forwardPhase(0, 0, false);
      backwardPhase(0, 0);
    } else {
      // Forward: the two subtrees side by side, their contributions to the top's rows kept apart and added
      // after; then the top. Back: the top, then the two subtrees side by side (they only read the top).
      onTwoThreads([this] { forwardPhase(1, 1, true); }, [this] { forwardPhase(0, 0, true); });
      for (int r : topRows_) {
        t_[r] -= topSum_[0][r] + topSum_[1][r];
        topSum_[0][r] = topSum_[1][r] = 0.0;
      }
      forwardPhase(2, 0, false);
      backwardPhase(2, 0);
      onTwoThreads([this] { backwardPhase(1, 1); }, [this] { backwardPhase(0, 0); });
    }
    for (int k = 0; k < n_; ++k) x[perm_[k]] = t_[k];  // b is read already: x may alias it
  }

 private:
  // The forward / back substitution over the supernodes of `phase` (in postorder / its reverse) with thread
  // `buffer`'s workspace; `top`: the top's rows kept apart in that thread's topSum_ (a subtree's thread).
  void forwardPhase(int phase, int buffer, bool top) {
    for (int J : phaseNodes_[phase]) forward(J, work_[buffer].data(), top ? topSum_[buffer].data() : nullptr);
  }
  void backwardPhase(int phase, int buffer) {
    const std::vector<int>& nodes = phaseNodes_[phase];
    for (auto J = nodes.rbegin(); J != nodes.rend(); ++J) backward(*J, work_[buffer].data());
  }

  // The substitutions go through Eigen rather than the BLAS: a supernode's triangular solve and product are
  // small, memory-bound level-2 operations, and OpenBLAS's dtrsv takes a lock and a buffer at every call
  // (measured, interleaved, warm steps: 26,000 discs 0.63 -> 0.47 s for 80 solves, 1,500 discs 6.6 -> 5.4 ms).

  // Forward substitution with supernode J's columns (unit diagonal for the LU); its rows below receive
  // L21 x_J, into topSum instead of t_ for the top's rows when topSum is given (a subtree's thread).
  void forward(int J, double* work, double* topSum) {
    const int k0 = super_[J], nc = super_[J + 1] - k0, nr = pi_[J + 1] - pi_[J], m = nr - nc;
    const ColumnBlock F(&lu_[luStart_[J]], nr, nc, Eigen::OuterStride<>(nr));  // [L11; L21]
    Eigen::Map<Eigen::VectorXd> xc(&t_[k0], nc);
    if (symmetric_)
      F.topRows(nc).triangularView<Eigen::Lower>().solveInPlace(xc);
    else
      F.topRows(nc).triangularView<Eigen::UnitLower>().solveInPlace(xc);
    if (m == 0) return;
    Eigen::Map<Eigen::VectorXd>(work, m).noalias() = F.bottomRows(m) * xc;
    const int* rows = &s_[pi_[J] + nc];
    if (topSum == nullptr) {
      for (int i = 0; i < m; ++i) t_[rows[i]] -= work[i];
    } else {
      for (int i = 0; i < m; ++i) {
        if (topColumn_[rows[i]])
          topSum[rows[i]] += work[i];
        else
          t_[rows[i]] -= work[i];
      }
    }
  }

  // Back substitution with supernode J: U (L' for the Cholesky).
  void backward(int J, double* work) {
    const int k0 = super_[J], nc = super_[J + 1] - k0, nr = pi_[J + 1] - pi_[J], m = nr - nc;
    const double* L = &lu_[luStart_[J]];
    const ColumnBlock F(L, nr, nc, Eigen::OuterStride<>(nr));  // [L11; L21], U11 in the LU's upper triangle
    Eigen::Map<Eigen::VectorXd> xc(&t_[k0], nc);
    if (m > 0) {
      const int* rows = &s_[pi_[J] + nc];
      for (int i = 0; i < m; ++i) work[i] = t_[rows[i]];
      const Eigen::Map<const Eigen::VectorXd> w(work, m);
      if (symmetric_)
        xc.noalias() -= F.bottomRows(m).transpose() * w;
      else
        xc.noalias() -= Eigen::Map<const Matrix>(L + static_cast<long>(nr) * nc, nc, m) * w;  // U12
    }
    if (symmetric_)
      F.topRows(nc).triangularView<Eigen::Lower>().transpose().solveInPlace(xc);
    else
      F.topRows(nc).triangularView<Eigen::Upper>().solveInPlace(xc);
  }

  // CHOLMOD's supernodal analysis of the upper triangle of the (symmetric) pattern.
  void symbolic(const SparsePattern& p) {
    std::vector<int> colPtr(static_cast<size_t>(n_) + 1, 0), rowIdx;
    rowIdx.reserve(static_cast<size_t>(p.nnz()) / 2 + n_);
    for (int j = 0; j < n_; ++j) {
      for (int e = p.colPtr[j]; e < p.colPtr[j + 1]; ++e)
        if (p.rowIdx[e] <= j) rowIdx.push_back(p.rowIdx[e]);
      colPtr[j + 1] = static_cast<int>(rowIdx.size());
    }
    cholmod_sparse a = cholmod_settings::patternView(n_, colPtr.data(), rowIdx.data(), rowIdx.size(), 1);
    common_.supernodal = CHOLMOD_SUPERNODAL;
    cholmod_settings::amalgamate(common_);  // CholmodSolver's, with zeroFraction_ of its explicit zeros
    for (double& z : common_.zrelax) z *= zeroFraction_;
    // The supervariables' graph analysed and expanded (a third of the nodes, a ninth of the entries in 2D),
    // unless an ordering is kept from the last pattern (reuseOrdering) or no columns merge: then the columns
    // themselves.
    std::vector<int>& first = firstColumn_;
    bool compressed = false;
    cholmod_factor* f = orderings_.analyseMerged(a, common_, ordering_, reuseOrdering_, first, compressed);
    if (f == nullptr || !f->is_super) throw std::runtime_error("CHOLMOD supernodal analysis failed");
    const int ns = static_cast<int>(f->nsuper);
    const auto* perm = static_cast<const int*>(f->Perm);
    const auto* super = static_cast<const int*>(f->super);
    const auto* pi = static_cast<const int*>(f->pi);
    const auto* s = static_cast<const int*>(f->s);
    if (compressed) {
      const int nodes = static_cast<int>(f->n);
      perm_ = orderings_.permutation();      // the supervariables' ordering expanded to the columns
      std::vector<int>& start = nodeStart_;  // the first column of the k-th supervariable in the new order
      start.assign(static_cast<size_t>(nodes) + 1, 0);
      for (int k = 0; k < nodes; ++k) start[k + 1] = start[k] + first[perm[k] + 1] - first[perm[k]];
      super_.resize(static_cast<size_t>(ns) + 1);
      pi_.resize(static_cast<size_t>(ns) + 1);
      s_.clear();
      pi_[0] = 0;
      for (int J = 0; J < ns; ++J) {
        super_[J] = start[super[J]];
        for (int e = pi[J]; e < pi[J + 1]; ++e)
          for (int c = start[s[e]]; c < start[s[e] + 1]; ++c) s_.push_back(c);
        pi_[J + 1] = static_cast<int>(s_.size());
      }
      super_[ns] = n_;
    } else {
      perm_.assign(perm, perm + n_);
      super_.assign(super, super + ns + 1);
      pi_.assign(pi, pi + ns + 1);
      s_.assign(s, s + pi[ns]);
    }
    cholmod_free_factor(&f, &common_);

    // Each supernode's rows: its own columns first, then the rows below, sorted (the extend-add and the
    // solves rely on it); the parent is the supernode of the first row below.
    colSuper_.resize(n_);
    for (int J = 0; J < ns; ++J)
      for (int k = super_[J]; k < super_[J + 1]; ++k) colSuper_[k] = J;
    parent_.assign(ns, -1);
    luStart_.assign(static_cast<size_t>(ns) + 1, 0);
    int maxRows = 1;
    long maxFront = 1;  // the largest update block (a front's rows and columns below its pivots) the thread buffers hold
    for (int J = 0; J < ns; ++J) {
      const int nc = super_[J + 1] - super_[J], nr = pi_[J + 1] - pi_[J];
      for (int k = 0; k < nc; ++k)
        if (s_[pi_[J] + k] != super_[J] + k) throw std::runtime_error("unexpected supernode row order");
      std::sort(s_.begin() + pi_[J] + nc, s_.begin() + pi_[J + 1]);
      if (nr > nc) parent_[J] = colSuper_[s_[pi_[J] + nc]];
      if (parent_[J] >= 0 && parent_[J] <= J) throw std::runtime_error("supernodes not in postorder");
      luStart_[J + 1] = luStart_[J] + static_cast<long>(nr) * nc + (symmetric_ ? 0L : static_cast<long>(nc) * (nr - nc));
      maxRows = std::max(maxRows, nr);
      maxFront = std::max(maxFront, static_cast<long>(nr - nc) * (nr - nc));
    }
    assignKeepingStorage(lu_, static_cast<size_t>(luStart_[ns]));
    maxRows_ = maxRows;
    maxFront_ = maxFront;
    t_.resize(n_);

    // The children of each supernode and, for each child, where its update rows sit in the parent's front.
    childStart_.assign(static_cast<size_t>(ns) + 1, 0);
    for (int J = 0; J < ns; ++J)
      if (parent_[J] >= 0) ++childStart_[parent_[J] + 1];
    for (int J = 0; J < ns; ++J) childStart_[J + 1] += childStart_[J];
    children_.resize(static_cast<size_t>(childStart_[ns]));
    std::vector<int> fill(childStart_.begin(), childStart_.end() - 1);
    for (int J = 0; J < ns; ++J)
      if (parent_[J] >= 0) children_[fill[parent_[J]]++] = J;
    relStart_.assign(static_cast<size_t>(ns) + 1, 0);
    for (int J = 0; J < ns; ++J) relStart_[J + 1] = relStart_[J] + static_cast<int>(updateRows(J));
    rel_.resize(static_cast<size_t>(relStart_[ns]));
    std::vector<int> where(n_, -1);
    for (int P = 0; P < ns; ++P) {
      for (int i = pi_[P]; i < pi_[P + 1]; ++i) where[s_[i]] = i - pi_[P];
      for (int c = childStart_[P]; c < childStart_[P + 1]; ++c) {
        const int C = children_[c], ncC = super_[C + 1] - super_[C];
        for (int i = pi_[C] + ncC, r = relStart_[C]; i < pi_[C + 1]; ++i, ++r) {
          if (where[s_[i]] < 0) throw std::runtime_error("a child's row missing in its parent");
          rel_[r] = where[s_[i]];
        }
      }
      for (int i = pi_[P]; i < pi_[P + 1]; ++i) where[s_[i]] = -1;
    }
    partition();
    planUpdates();
    const int buffers = parallel_ ? 2 : 1;
    for (int b = 0; b < 2; ++b) {
      assignKeepingStorage(front_[b], b < buffers ? static_cast<size_t>(maxFront_) : 0);
      work_[b].assign(b < buffers ? maxRows_ : 0, 0.0);
      topSum_[b].assign(parallel_ ? n_ : 0, 0.0);
    }
  }

  // With two threads: the supernodes split into two sets of whole subtrees, one per thread, and the top (their
  // ancestors), factorised after both. From the root down, the heaviest subtree is split into its children
  // (its root joins the top) until the subtrees' work, dealt to the two threads heaviest first, is balanced
  // to 10 % of the total; below kParallelFlops of work, or unbalanced after kSplitDepth splits, one thread.
  void partition() {
    const int ns = static_cast<int>(super_.size()) - 1;
    phase_.assign(ns, 0);
    parallel_ = false;
    std::vector<double> work(ns), subtree(ns, 0.0);
    std::vector<int> first(ns);
    double total = 0.0;
    for (int J = 0; J < ns; ++J) {
      const double nc = super_[J + 1] - super_[J], m = static_cast<double>(updateRows(J));
      work[J] = nc * nc * nc / 3 + nc * nc * m + nc * m * m;  // the Cholesky's; the LU's is twice
      total += work[J];
      first[J] = J;
    }
    for (int J = 0; J < ns; ++J) {
      subtree[J] += work[J];
      if (parent_[J] >= 0) {
        subtree[parent_[J]] += subtree[J];
        first[parent_[J]] = std::min(first[parent_[J]], first[J]);
      }
    }
    std::vector<int> count(ns, 1);
    bool contiguous = true;
    for (int J = 0; J < ns; ++J) {
      if (parent_[J] >= 0) count[parent_[J]] += count[J];
      contiguous = contiguous && J - first[J] + 1 == count[J];  // a postorder: each subtree a range
    }
    if (threads_ >= 2 && total >= kParallelFlops && contiguous) {
      std::vector<int> candidates, top;
      for (int J = 0; J < ns; ++J)
        if (parent_[J] < 0) candidates.push_back(J);
      for (int split = 0; split <= kSplitDepth; ++split) {
        std::sort(candidates.begin(), candidates.end(), [&](int a, int b) { return subtree[a] > subtree[b]; });
        double bins[2] = {0.0, 0.0};
        std::vector<int> bin(candidates.size());
        for (size_t c = 0; c < candidates.size(); ++c) {
          bin[c] = bins[0] <= bins[1] ? 0 : 1;
          bins[bin[c]] += subtree[candidates[c]];
        }
        if (candidates.size() >= 2 && std::abs(bins[0] - bins[1]) <= 0.1 * total) {
          for (size_t c = 0; c < candidates.size(); ++c)
            for (int J = first[candidates[c]]; J <= candidates[c]; ++J) phase_[J] = bin[c];
          for (int J : top) phase_[J] = 2;
          parallel_ = true;
          break;
        }
        const int heaviest = candidates[0];
        candidates.erase(candidates.begin());
        top.push_back(heaviest);
        for (int c = childStart_[heaviest]; c < childStart_[heaviest + 1]; ++c) candidates.push_back(children_[c]);
        if (candidates.empty()) break;
      }
    }
    for (auto& nodes : phaseNodes_) nodes.clear();
    for (int J = 0; J < ns; ++J) phaseNodes_[phase_[J]].push_back(J);  // all phase 0 unless parallel
    topColumn_.assign(n_, 0);
    topRows_.clear();
    for (int J : phaseNodes_[2])
      for (int k = super_[J]; k < super_[J + 1]; ++k) {
        topColumn_[k] = 1;
        topRows_.push_back(k);
      }
  }

  // Where each supernode's update matrix (m x m, m its rows below its columns) waits for its parent: on a
  // stack, since in a postorder a supernode's children are the last ones pushed when it is reached (checked;
  // without a postorder each update gets its own place).
  void planUpdates() {
    const int ns = static_cast<int>(super_.size()) - 1;
    updateAt_.assign(ns, 0);
    long base = 0;
    for (const std::vector<int>& nodes : phaseNodes_) {
      std::vector<int> stack;
      long top = base, most = base;
      bool postorder = true;
      for (int J : nodes) {
        // J's children of this phase are the last pushed (a child of another phase is a subtree's root,
        // kept in that phase's region)
        std::vector<int> own;
        for (int c = childStart_[J]; c < childStart_[J + 1]; ++c)
          if (phase_[children_[c]] == phase_[J]) own.push_back(children_[c]);
        const int k = static_cast<int>(own.size());
        if (static_cast<int>(stack.size()) < k ||
            !std::equal(own.begin(), own.end(), stack.end() - k)) {
          postorder = false;
          break;
        }
        stack.resize(stack.size() - k);
        if (k > 0) top = updateAt_[own[0]];
        const long m = updateRows(J);
        updateAt_[J] = top;
        top += m * m;
        most = std::max(most, top);
        stack.push_back(J);
      }
      if (!postorder) {  // each update its own place
        top = base;
        for (int J : nodes) {
          updateAt_[J] = top;
          top += updateRows(J) * updateRows(J);
        }
        most = top;
      }
      base = most;
    }
    assignKeepingStorage(updates_, static_cast<size_t>(std::max(base, 1L)));
  }

  long updateRows(int J) const { return (pi_[J + 1] - pi_[J]) - (super_[J + 1] - super_[J]); }

  // Where each entry of the pattern goes: the front of the supernode of its (permuted) smaller index, at its
  // row and column there (column-major, the front's leading dimension its row count).
  void entries(const SparsePattern& p) {
    const int ns = static_cast<int>(super_.size()) - 1;
    std::vector<int> inverse(n_);
    for (int k = 0; k < n_; ++k) inverse[perm_[k]] = k;
    std::vector<int> super(static_cast<size_t>(p.nnz()));
    std::vector<int> where(n_, -1);
    // Row positions within each supernode's row list, looked up per supernode (entries bucketed first).
    entryStart_.assign(static_cast<size_t>(ns) + 1, 0);
    for (int j = 0; j < n_; ++j)
      for (int e = p.colPtr[j]; e < p.colPtr[j + 1]; ++e) {
        super[e] = colSuper_[std::min(inverse[p.rowIdx[e]], inverse[j])];
        ++entryStart_[super[e] + 1];
      }
    for (int J = 0; J < ns; ++J) entryStart_[J + 1] += entryStart_[J];
    entrySource_.resize(static_cast<size_t>(p.nnz()));
    std::vector<int> fill(entryStart_.begin(), entryStart_.end() - 1);
    for (int j = 0; j < n_; ++j)
      for (int e = p.colPtr[j]; e < p.colPtr[j + 1]; ++e) entrySource_[fill[super[e]]++] = e;
    entryOffset_.resize(static_cast<size_t>(p.nnz()));
    std::vector<int> colOf(static_cast<size_t>(p.nnz()));
    for (int j = 0; j < n_; ++j)
      for (int e = p.colPtr[j]; e < p.colPtr[j + 1]; ++e) colOf[e] = j;
    for (int J = 0; J < ns; ++J) {
      const int nr = pi_[J + 1] - pi_[J], nc = super_[J + 1] - super_[J];
      for (int i = pi_[J]; i < pi_[J + 1]; ++i) where[s_[i]] = i - pi_[J];
      for (int q = entryStart_[J]; q < entryStart_[J + 1]; ++q) {
        const int e = entrySource_[q];
        int r = where[inverse[p.rowIdx[e]]], c = where[inverse[colOf[e]]];
        if (r < 0 || c < 0) throw std::runtime_error("an entry outside its supernode's front");
        if (symmetric_ && r < c) std::swap(r, c);  // the front's lower triangle
        entryOffset_[q] = splitOffset(r, c, nr, nc);
      }
      for (int i = pi_[J]; i < pi_[J + 1]; ++i) where[s_[i]] = -1;
    }
  }

  // A front in parts (factorNodes): its columns [F11; F21] in place in the factor's storage (offsets below
  // nr nc, leading dimension nr); the LU's rows F12 in place too, where U12 goes (the next nc m offsets,
  // leading dimension nc); and the update block F22 in the thread's front buffer (the offsets from there on,
  // leading dimension m = nr - nc). The Cholesky's entries have r >= c (lower triangles).
  int splitOffset(int r, int c, int nr, int nc) const {
    const int m = nr - nc;
    if (c < nc) return r + c * nr;
    if (symmetric_) return nr * nc + (r - nc) + (c - nc) * m;
    if (r < nc) return nr * nc + r + (c - nc) * nc;
    return nr * nc + nc * m + (r - nc) + (c - nc) * m;
  }

  // A non-finite entry of K fails the factorisation where its front is assembled (factorNodes: each entry
  // of the pattern is placed in exactly one front), on the threads that assemble them. With finite entries a
  // non-finite factor entry (an overflow) cannot go unnoticed: every entry of row i of L (and of column i of
  // U) enters pivot i, which the pivot tests reject when it is not finite; the Cholesky's diagonal only
  // decreases, so no pivot becomes +inf.
  bool numeric(const double* values) {
    const SerialBlas serial;
    if (!parallel_) return factorNodes(phaseNodes_[0], values, front_[0].data());
    bool ok = true, otherOk = true;
    onTwoThreads([&] { otherOk = factorNodes(phaseNodes_[1], values, front_[1].data()); },
                 [&] { ok = factorNodes(phaseNodes_[0], values, front_[0].data()); });
    return ok && otherOk && factorNodes(phaseNodes_[2], values, front_[0].data());
  }

  // The supernodes `nodes` (in postorder), each front assembled in `front` (the LU's; the Cholesky's in
  // choleskyNodes).
  bool factorNodes(const std::vector<int>& nodes, const double* values, double* front) {
    if (symmetric_) return choleskyNodes(nodes, values, front);
    for (int J : nodes) {
      const int nc = super_[J + 1] - super_[J], nr = pi_[J + 1] - pi_[J], m = nr - nc;
      double* L = &lu_[luStart_[J]];  // [F11; F21] (nr x nc), then F12 (nc x m)
      double* S = front;
      const long split = static_cast<long>(nr) * nc + static_cast<long>(nc) * m;
      std::fill(L, L + split, 0.0);
      std::fill(S, S + static_cast<long>(m) * m, 0.0);
      const auto entry = [L, S, split](long at) -> double& { return at < split ? L[at] : S[at - split]; };
      const auto column = [L, S, nr, nc, m](int c) {
        if (c < nc) return FrontColumn{L + static_cast<long>(c) * nr, 0, nullptr, nr};
        return FrontColumn{L + static_cast<long>(nr) * nc + static_cast<long>(c - nc) * nc, 0,
                           S + static_cast<long>(c - nc) * m, nc};
      };
      if (!assemble(J, values, false, entry, column)) return false;
      if (!splitLu(L, nr, nc, S)) return false;
      if (m > 0) std::copy(S, S + static_cast<long>(m) * m, &updates_[updateAt_[J]]);
    }
    return true;
  }

  // A front's column c: its entry in the front's row r at at[r - firstRow] (firstRow <= r < splitRow), and
  // from splitRow on at below[r - splitRow] (the LU's columns right of the pivots: F12 above, F22 below).
  struct FrontColumn {
    double* at;
    int firstRow;
    double* below;
    int splitRow;
  };

  // Adds supernode J's entries of K (entry(offset): the front's entry at a pattern offset, entries()) and its
  // children's update matrices (column(c): the front's column c; their lower triangles only when `lower`)
  // into its zeroed front. false: a non-finite entry.
  template <class Entry, class Column>
  bool assemble(int J, const double* values, bool lower, const Entry& entry, const Column& column) const {
    double finite = 0.0;  // stays 0 unless an entry is infinite or NaN (x * 0)
    for (int q = entryStart_[J]; q < entryStart_[J + 1]; ++q) {
      const double x = values[entrySource_[q]];
      finite += x * 0.0;
      entry(entryOffset_[q]) += x;
    }
    if (!(finite == 0.0)) return false;
    for (int c = childStart_[J]; c < childStart_[J + 1]; ++c) {
      const int C = children_[c];
      const int mC = static_cast<int>(updateRows(C));
      const int* rel = &rel_[relStart_[C]];
      const double* u = &updates_[updateAt_[C]];
      for (int jj = 0; jj < mC; ++jj) {
        const FrontColumn col = column(rel[jj]);
        const double* ucol = u + static_cast<long>(jj) * mC;
        int ii = lower ? jj : 0;
        for (; ii < mC && rel[ii] < col.splitRow; ++ii) col.at[rel[ii] - col.firstRow] += ucol[ii];
        for (; ii < mC; ++ii) col.below[rel[ii] - col.splitRow] += ucol[ii];  // rel is ascending
      }
    }
    return true;
  }

  // The Cholesky's fronts, each in two parts (splitOffset): the columns [F11; F21] (nr x nc) assembled and
  // factorised where the factor keeps them, and the update block F22 (m x m) in `front`, from which it is
  // copied to wait for the parent. Only lower triangles are read and written.
  bool choleskyNodes(const std::vector<int>& nodes, const double* values, double* front) {
    for (int J : nodes) {
      const int nc = super_[J + 1] - super_[J], nr = pi_[J + 1] - pi_[J], m = nr - nc;
      double* L = &lu_[luStart_[J]];
      double* S = front;
      for (int j = 0; j < nc; ++j) std::fill(L + static_cast<long>(j) * nr + j, L + static_cast<long>(j + 1) * nr, 0.0);
      for (int j = 0; j < m; ++j) std::fill(S + static_cast<long>(j) * m + j, S + static_cast<long>(j + 1) * m, 0.0);
      const long split = static_cast<long>(nr) * nc;
      const auto entry = [L, S, split](long at) -> double& { return at < split ? L[at] : S[at - split]; };
      const auto column = [L, S, nr, nc, m](int c) {
        return c < nc ? FrontColumn{L + static_cast<long>(c) * nr, 0, nullptr, nr}
                      : FrontColumn{S + static_cast<long>(c - nc) * m, nc, nullptr, nr};
      };
      if (!assemble(J, values, true, entry, column)) return false;
      if (!splitCholesky(L, nr, nc, S)) return false;
      if (m > 0) {
        double* u = &updates_[updateAt_[J]];
        for (int j = 0; j < m; ++j)
          std::copy(S + static_cast<long>(j) * m + j, S + static_cast<long>(j + 1) * m, u + static_cast<long>(j) * m + j);
      }
    }
    return true;
  }

  // The largest magnitude of x[0 .. n): four independent maxima (the same value as one running maximum, in a
  // quarter of the dependent steps; NaNs are skipped as by std::max(scale, NaN)).
  static double largestMagnitude(const double* x, int n) {
    double a[4] = {0.0, 0.0, 0.0, 0.0};
    int i = 0;
    for (; i + 4 <= n; i += 4)
      for (int k = 0; k < 4; ++k) a[k] = std::max(a[k], std::abs(x[i + k]));
    for (; i < n; ++i) a[0] = std::max(a[0], std::abs(x[i]));
    return std::max(std::max(a[0], a[1]), std::max(a[2], a[3]));
  }

  // The first nc pivots of an nr x nr front held in parts (splitOffset): L = [F11; F21] (nr x nc, leading
  // dimension nr), U = F12 (nc x m, leading dimension nc) and S = F22 (m x m, leading dimension m), column-major;
  // unpivoted, right-looking in panels of kPanel columns: each panel's diagonal block by loops, then BLAS for
  // the panel's rows and columns below and to the right (L21 = F21 U11^{-1}, U12 = L11^{-1} F12) and the
  // trailing update F22 - L21 U12 in its parts (L's columns to the panel's right, U's rows below the panel,
  // and S, which after the last panel is the update matrix passed to the parent). A pivot below kPivotFloor
  // times its column's largest entry in the front fails it.
  static bool splitLu(double* L, int nr, int nc, double* S) {
    const double one = 1.0, minusOne = -1.0;
    const int m = nr - nc;
    double* U = L + static_cast<long>(nr) * nc;
    for (int k0 = 0; k0 < nc; k0 += kPanel) {
      const int b = std::min(kPanel, nc - k0);
      double* d = L + k0 + static_cast<long>(k0) * nr;  // the panel's diagonal block
      for (int k = 0; k < b; ++k) {
        double* ck = d + static_cast<long>(k) * nr;
        const double pivot = ck[k];
        const double scale = largestMagnitude(L + static_cast<long>(k0 + k) * nr, nr);
        if (!(std::abs(pivot) > kPivotFloor * scale)) return false;
        const double inverse = 1.0 / pivot;
        for (int i = k + 1; i < b; ++i) ck[i] *= inverse;
        for (int j = k + 1; j < b; ++j) {
          double* cj = d + static_cast<long>(j) * nr;
          const double a = cj[k];
          for (int i = k + 1; i < b; ++i) cj[i] -= ck[i] * a;
        }
      }
      const int rest = nr - k0 - b, width = nc - k0 - b;  // rows below the panel, L's columns to its right
      if (rest == 0) continue;
      double* below = d + b;  // rows k0 + b .., the panel's columns
      dtrsm_("R", "U", "N", "N", &rest, &b, &one, d, &nr, below, &nr);
      double* right = d + static_cast<long>(b) * nr;  // the panel's rows, L's columns k0 + b .. nc
      double* rightU = U + k0;                        // the panel's rows of U, columns nc ..
      if (width > 0) dtrsm_("L", "L", "N", "U", &b, &width, &one, d, &nr, right, &nr);
      if (m > 0) dtrsm_("L", "L", "N", "U", &b, &m, &one, d, &nr, rightU, &nc);
      if (width > 0) dgemm_("N", "N", &rest, &width, &b, &minusOne, below, &nr, right, &nr, &one, right + b, &nr);
      if (m > 0 && width > 0)
        dgemm_("N", "N", &width, &m, &b, &minusOne, below, &nr, rightU, &nc, &one, rightU + b, &nc);
      if (m > 0) dgemm_("N", "N", &m, &m, &b, &minusOne, below + width, &nr, rightU, &nc, &one, S, &m);
    }
    return true;
  }

  // The same for the Cholesky factorisation of a front in two parts: the columns L = [F11; F21] (nr x nc,
  // leading dimension nr) and the update block S = F22 (leading dimension m = nr - nc), lower triangles.
  // Each panel's diagonal block by loops (a pivot that is not positive: not positive definite), then its
  // rows below, L21 = F21 L11^{-T}, and the update of L's columns to its right; the update block once at the
  // end, S - L21 L21' with all nc columns in one product.
  static bool splitCholesky(double* L, int nr, int nc, double* S) {
    const double one = 1.0, minusOne = -1.0;
    const int m = nr - nc;
    for (int k0 = 0; k0 < nc; k0 += kPanel) {
      const int b = std::min(kPanel, nc - k0);
      double* d = L + k0 + static_cast<long>(k0) * nr;
      for (int k = 0; k < b; ++k) {
        double* ck = d + static_cast<long>(k) * nr;
        if (!(ck[k] > 0.0)) return false;
        const double root = std::sqrt(ck[k]), inverse = 1.0 / root;
        ck[k] = root;
        for (int i = k + 1; i < b; ++i) ck[i] *= inverse;
        for (int j = k + 1; j < b; ++j) {
          double* cj = d + static_cast<long>(j) * nr;
          const double a = ck[j];
          for (int i = j; i < b; ++i) cj[i] -= ck[i] * a;
        }
      }
      const int rest = nr - k0 - b, width = nc - k0 - b;  // rows below the panel, L's columns to its right
      if (rest == 0) continue;
      double* below = d + b;
      dtrsm_("R", "L", "T", "N", &rest, &b, &one, d, &nr, below, &nr);
      if (width == 0) continue;
      double* trailing = d + b + static_cast<long>(b) * nr;
      dsyrk_("L", "N", &width, &b, &minusOne, below, &nr, &one, trailing, &nr);
      if (m > 0) dgemm_("N", "T", &m, &width, &b, &minusOne, below + width, &nr, below, &nr, &one, trailing + width, &nr);
    }
    if (m > 0) dsyrk_("L", "N", &m, &nc, &minusOne, L + nc, &nr, &one, S, &m);
    return true;
  }

  Ordering ordering_;
  bool symmetric_;
  int threads_;
  bool reuseOrdering_;
  double zeroFraction_;  ///< of CHOLMOD's explicit zeros allowed in amalgamated supernodes (zrelax)
  cholmod_settings::OrderingMemory orderings_;
  bool parallel_ = false;                   // two threads (partition)
  std::vector<int> phase_;                  // per supernode: 0, 1 (a thread's subtrees) or 2 (the top)
  std::vector<int> phaseNodes_[3];          // the supernodes of each phase, in postorder
  std::vector<char> topColumn_;             // per column: in the top
  std::vector<int> topRows_;                // the top's columns
  int maxRows_ = 1;
  long maxFront_ = 1;
  cholmod_common common_{};
  const SparsePattern* pattern_ = nullptr;
  int n_ = 0;
  std::vector<int> firstColumn_, nodeStart_;  // symbolic(): the supervariables' columns
  std::vector<int> perm_;                   // the fill-reducing ordering: row k of P K P' is row perm_[k] of K
  std::vector<int> super_, pi_, s_;         // supernodes: first columns, row-list pointers, row lists
  std::vector<int> colSuper_, parent_;      // supernode of each column, parent of each supernode
  std::vector<int> childStart_, children_;  // children of each supernode
  std::vector<int> relStart_, rel_;         // a child's update rows in its parent's front
  std::vector<int> entryStart_, entrySource_, entryOffset_;  // the pattern's entries, per front
  std::vector<long> luStart_;               // per supernode: L (nr x nc, U11 above) then U12 (nc x (nr - nc))
  std::vector<double> lu_;
  std::vector<double> front_[2];           // a front per thread
  std::vector<long> updateAt_;              // where each supernode's update matrix waits (planUpdates)
  std::vector<double> updates_;
  std::vector<double> work_[2];            // a solve's gather buffer per thread
  std::vector<double> topSum_[2];          // a thread's forward contributions to the top's rows
  std::vector<double> t_;
  std::unique_ptr<LinearSolver> fallback_;  // KLU, once a pivot failed
  bool useFallback_ = false;
};

}  // namespace

std::unique_ptr<LinearSolver> makeSupernodalLuSolver(Ordering ordering, int threads, bool reuseOrdering,
                                                    double zeroFraction) {
  return std::make_unique<Multifrontal>(ordering, false, threads, reuseOrdering, zeroFraction);
}

std::unique_ptr<LinearSolver> makeMultifrontalCholeskySolver(Ordering ordering, int threads, bool reuseOrdering,
                                                            double zeroFraction) {
  return std::make_unique<Multifrontal>(ordering, true, threads, reuseOrdering, zeroFraction);
}

}  // namespace gcd
