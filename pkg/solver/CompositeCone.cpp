#include "solver/CompositeCone.hpp"

#include "util/TwoThreads.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace gcd {

const char* toString(ConeKind kind) {
  switch (kind) {
    case ConeKind::Orthant: return "orthant";
    case ConeKind::SecondOrderCone: return "soc";
  }
  return "unknown";
}

template <class F>
void CompositeCone::forEach(F&& f) const {
  for (const Segment& seg : segments_) {
    if (seg.kind == ConeKind::Orthant)
      f(orthants_[seg.index], seg.start);
    else
      f(socs_[seg.index], seg.start);
  }
}

template <class F>
void CompositeCone::forEach(F&& f) {
  for (const Segment& seg : segments_) {
    if (seg.kind == ConeKind::Orthant)
      f(orthants_[seg.index], seg.start);
    else
      f(socs_[seg.index], seg.start);
  }
}

void CompositeCone::build(const std::vector<ConeKind>& kinds, const std::vector<int>& rowStart) {
  segments_.clear();
  orthants_.clear();
  socs_.clear();
  const int blocks = static_cast<int>(kinds.size());
  blockSegment_.resize(blocks);
  blockFirstRow_.resize(blocks);
  rows_ = rowStart.back();
  degree_ = 0;
  for (int b = 0; b < blocks;) {
    const int start = rowStart[b];
    if (kinds[b] == ConeKind::SecondOrderCone) {
      const int size = rowStart[b + 1] - start;
      segments_.push_back({ConeKind::SecondOrderCone, static_cast<int>(socs_.size()), start});
      socs_.emplace_back(size);
      blockSegment_[b] = static_cast<int>(segments_.size()) - 1;
      blockFirstRow_[b] = 0;
      degree_ += 1;
      ++b;
      continue;
    }
    int e = b;
    while (e < blocks && kinds[e] == ConeKind::Orthant) {
      blockSegment_[e] = static_cast<int>(segments_.size());
      blockFirstRow_[e] = rowStart[e] - start;
      ++e;
    }
    const int size = rowStart[e] - start;
    segments_.push_back({ConeKind::Orthant, static_cast<int>(orthants_.size()), start});
    orthants_.emplace_back(size);
    degree_ += size;
    b = e;
  }
}

const SecondOrderCone& CompositeCone::secondOrderCone(int block) const {
  const Segment& seg = segments_.at(blockSegment_.at(block));
  if (seg.kind != ConeKind::SecondOrderCone)
    throw std::logic_error("CompositeCone::secondOrderCone: block " + std::to_string(block) + " is an orthant");
  return socs_[seg.index];
}

void CompositeCone::buildOrthant(int rows) {
  build(std::vector<ConeKind>(1, ConeKind::Orthant), std::vector<int>{0, rows});
}

double CompositeCone::minSpectral(const Eigen::VectorXd& x) const {
  double v = std::numeric_limits<double>::infinity();
  forEach([&](const auto& cone, int start) { v = std::min(v, cone.minSpectral(x.data() + start)); });
  return v;
}

double CompositeCone::unitDot(const Eigen::VectorXd& x) const {
  double v = 0.0;
  forEach([&](const auto& cone, int start) { v += cone.unitDot(x.data() + start); });
  return v;
}

double CompositeCone::jordanVectorSum(const Eigen::VectorXd& s, const Eigen::VectorXd& z) const {
  double v = 0.0;
  for (const Segment& seg : segments_) {
    if (seg.kind != ConeKind::SecondOrderCone) continue;
    const double *a = s.data() + seg.start, *b = z.data() + seg.start;
    double sq = 0.0;
    for (int k = 1; k < socs_[seg.index].size(); ++k) {
      const double x = a[0] * b[k] + b[0] * a[k];
      sq += x * x;
    }
    v += std::sqrt(sq);
  }
  return v;
}

void CompositeCone::shiftByUnit(Eigen::VectorXd& x, double alpha) const {
  forEach([&](const auto& cone, int start) { cone.shiftByUnit(x.data() + start, alpha); });
}

void CompositeCone::floorInterior(Eigen::VectorXd& x, double floor) const {
  forEach([&](const auto& cone, int start) { cone.floorInterior(x.data() + start, floor); });
}

double CompositeCone::stepLength(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const {
  double alpha = std::numeric_limits<double>::infinity();
  forEach([&](const auto& cone, int start) {
    alpha = std::min(alpha, cone.stepLength(x.data() + start, dx.data() + start));
  });
  return alpha;
}

// With two threads (setThreads) and at least kParallelRows rows, s's step on one and z's on the other (a
// minimum: the same number either way). At 100,000 discs (676,000 rows) ten of these per iteration took
// ≈ 0.4 s of a 15.5 s step.
double CompositeCone::stepLength(const Eigen::VectorXd& s, const Eigen::VectorXd& ds, const Eigen::VectorXd& z,
                                 const Eigen::VectorXd& dz) const {
  if (threads_ < 2 || degree_ < kParallelRows) return std::min(stepLength(s, ds), stepLength(z, dz));
  double alphaS = 0.0, alphaZ = 0.0;
  onTwoThreads([&] { alphaZ = stepLength(z, dz); }, [&] { alphaS = stepLength(s, ds); });
  return std::min(alphaS, alphaZ);
}

void CompositeCone::setIdentityScaling() {
  forEach([](auto& cone, int) { cone.setIdentityScaling(); });
}

bool CompositeCone::updateScaling(const Eigen::VectorXd& s, const Eigen::VectorXd& z, double rho) {
  bool ok = true;
  forEach([&](auto& cone, int start) { ok = cone.updateScaling(s.data() + start, z.data() + start, rho) && ok; });
  return ok;
}

void CompositeCone::mulW2(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  forEach([&](const auto& cone, int start) { cone.mulW2(x.data() + start, y.data() + start); });
}

void CompositeCone::mulRegularizedInverse(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  forEach([&](const auto& cone, int start) { cone.mulRegularizedInverse(x.data() + start, y.data() + start); });
}

void CompositeCone::addReduced(int block, const double* a, int rows, int nd, double* kValues, const int* map) const {
  const Segment& seg = segments_[blockSegment_[block]];
  if (seg.kind == ConeKind::Orthant)
    orthants_[seg.index].addReduced(a, rows, nd, blockFirstRow_[block], kValues, map);
  else
    socs_[seg.index].addReduced(a, rows, nd, 0, kValues, map);
}

void CompositeCone::addReducedWithin(int block, const double* a, int rows, int nd, double* kValues, const int* map,
                                     int lo, int hi) const {
  orthants_[segments_[blockSegment_[block]].index].addReducedWithin(a, rows, nd, blockFirstRow_[block], kValues, map,
                                                                    lo, hi);
}

void CompositeCone::affineRhs(const Eigen::VectorXd& s, const Eigen::VectorXd& z, Eigen::VectorXd& d) const {
  forEach([&](const auto& cone, int k) { cone.affineRhs(s.data() + k, z.data() + k, d.data() + k); });
}

void CompositeCone::centredRhs(const Eigen::VectorXd& s, const Eigen::VectorXd& z, double sigmaMu,
                               Eigen::VectorXd& d) const {
  forEach([&](const auto& cone, int k) { cone.centredRhs(s.data() + k, z.data() + k, sigmaMu, d.data() + k); });
}

void CompositeCone::combinedRhs(const Eigen::VectorXd& s, const Eigen::VectorXd& z, const Eigen::VectorXd& ds,
                                const Eigen::VectorXd& dz, double sigmaMu, Eigen::VectorXd& d) const {
  forEach([&](const auto& cone, int k) {
    cone.combinedRhs(s.data() + k, z.data() + k, ds.data() + k, dz.data() + k, sigmaMu, d.data() + k);
  });
}

void CompositeCone::gondzioCorrection(const Eigen::VectorXd& s, const Eigen::VectorXd& z, const Eigen::VectorXd& ds,
                                      const Eigen::VectorXd& dz, double alpha, double lo, double hi,
                                      Eigen::VectorXd& d) const {
  forEach([&](const auto& cone, int k) {
    cone.gondzioCorrection(s.data() + k, z.data() + k, ds.data() + k, dz.data() + k, alpha, lo, hi, d.data() + k);
  });
}

void CompositeCone::rhsShift(const Eigen::VectorXd& z, const Eigen::VectorXd& d, Eigen::VectorXd& y) const {
  forEach([&](const auto& cone, int k) { cone.rhsShift(z.data() + k, d.data() + k, y.data() + k); });
}

}  // namespace gcd
