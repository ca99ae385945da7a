// Products with a block-sparse matrix whose block b owns rows [start[b], start[b+1]), the unknowns
// dofs[dofStart[b] ..] and a dense row-major matrix at values[valueStart[b]] (ConicProblem's A, LcpProblem's B).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace gcd {

/// The rows of blocks [first, last) of out = M y (out already sized).
inline void blockMultiplyRows(int first, int last, const std::vector<int>& start, const std::vector<int>& dofStart,
                              const std::vector<int>& dofs, const std::vector<int>& valueStart,
                              const std::vector<double>& values, const Eigen::VectorXd& y, Eigen::VectorXd& out) {
  for (int b = first; b < last; ++b) {
    const int nd = dofStart[b + 1] - dofStart[b];
    const int* d = &dofs[dofStart[b]];
    const double* a = values.data() + valueStart[b];
    for (int r = start[b]; r < start[b + 1]; ++r, a += nd) {
      double sum = 0.0;
      for (int k = 0; k < nd; ++k) sum += a[k] * y[d[k]];
      out[r] = sum;
    }
  }
}

/// out = M y (size start.back())
inline void blockMultiply(int blocks, const std::vector<int>& start, const std::vector<int>& dofStart,
                          const std::vector<int>& dofs, const std::vector<int>& valueStart,
                          const std::vector<double>& values, const Eigen::VectorXd& y, Eigen::VectorXd& out) {
  out.resize(start.back());
  blockMultiplyRows(0, blocks, start, dofStart, dofs, valueStart, values, y, out);
}

/// out += Sign M' x (Sign = +1 or -1; rows with x_r = 0 skipped)
template <int Sign>
void blockTransposeAdd(int blocks, const std::vector<int>& start, const std::vector<int>& dofStart,
                       const std::vector<int>& dofs, const std::vector<int>& valueStart,
                       const std::vector<double>& values, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  static_assert(Sign == 1 || Sign == -1, "Sign is +1 or -1");
  for (int b = 0; b < blocks; ++b) {
    const int nd = dofStart[b + 1] - dofStart[b];
    const int* d = &dofs[dofStart[b]];
    const double* a = values.data() + valueStart[b];
    for (int r = start[b]; r < start[b + 1]; ++r, a += nd) {
      const double xr = x[r];
      if (xr == 0.0) continue;
      for (int k = 0; k < nd; ++k) {
        if (Sign > 0)
          out[d[k]] += a[k] * xr;
        else
          out[d[k]] -= a[k] * xr;
      }
    }
  }
}

}  // namespace gcd
