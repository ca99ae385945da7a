#include "util/Packing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gcd {
namespace {

const double kPi = 3.14159265358979323846;
const double kInf = std::numeric_limits<double>::infinity();

// Column-major grid of square cells that grows upward as discs are added.
class Grid {
 public:
  Grid(double width, double cell) : cell_(cell), cols_(static_cast<size_t>(std::ceil(width / cell)) + 1) {}
  void add(int id, const Vec2& p) {
    auto& col = cols_[column(p.x())];
    const size_t row = static_cast<size_t>(std::max(0.0, std::floor(p.y() / cell_)));
    if (col.size() <= row) col.resize(row + 1);
    col[row].push_back(id);
  }
  template <class F>
  void forBox(double x0, double x1, double y0, double y1, F&& f) const {
    const size_t c0 = column(x0), c1 = column(x1);
    for (size_t c = c0; c <= c1; ++c) {
      const auto& col = cols_[c];
      const long r0 = std::max(0L, static_cast<long>(std::floor(y0 / cell_)));
      const long r1 = std::min(static_cast<long>(col.size()) - 1, static_cast<long>(std::floor(y1 / cell_)));
      for (long r = r0; r <= r1; ++r)
        for (int id : col[static_cast<size_t>(r)]) f(id);
    }
  }

 private:
  size_t column(double x) const {
    const long c = static_cast<long>(std::floor(x / cell_));
    return static_cast<size_t>(std::clamp(c, 0L, static_cast<long>(cols_.size()) - 1));
  }
  double cell_;
  std::vector<std::vector<std::vector<int>>> cols_;
};

// Angle in [0, 2 pi).
double wrap(double a) {
  a = std::fmod(a, 2 * kPi);
  return a < 0 ? a + 2 * kPi : a;
}

struct Deposit {
  const DepositionSpec& spec;
  std::vector<Vec2> pos;
  std::vector<double> rad;
  Grid grid;
  double maxTop = 0.0;

  explicit Deposit(const DepositionSpec& s) : spec(s), grid(s.width, 2.0 * s.rMax) {}

  // Falls from (x, yStart) straight down; returns the landing height and the support (-1: floor).
  std::pair<double, int> fall(double x, double yStart, double r) const {
    double best = r;
    int support = -1;
    const double reach = r + spec.rMax;
    grid.forBox(x - reach, x + reach, 0.0, std::min(yStart, maxTop + reach) + reach, [&](int m) {
      const double dx = x - pos[m].x();
      const double R = r + rad[m];
      if (std::abs(dx) >= R) return;
      const double h = pos[m].y() + std::sqrt(R * R - dx * dx);
      if (h <= yStart + 1e-12 * R && h > best) {
        best = h;
        support = m;
      }
    });
    return {best, support};
  }

  void place(const Vec2& p, double r) {
    const int id = static_cast<int>(pos.size());
    pos.push_back(p);
    rad.push_back(r);
    grid.add(id, p);
    maxTop = std::max(maxTop, p.y() + r);
  }

  void drop(double x, double r) {
    auto [y, pivot] = fall(x, kInf, r);
    Vec2 p(x, y);
    const double W = spec.width;
    for (int iter = 0; iter < 10000 && pivot >= 0; ++iter) {
      const Vec2 c = pos[pivot];
      const double R = r + rad[pivot];
      const double theta0 = std::atan2(p.y() - c.y(), p.x() - c.x());
      const int dir = p.x() >= c.x() ? -1 : 1;  // roll downhill: towards theta = 0 (right) or pi (left)
      const double span = dir < 0 ? theta0 : kPi - theta0;
      if (span <= 0) {  // at or below the pivot's centre: leave it and fall
        std::tie(y, pivot) = fall(p.x(), p.y(), r);
        p.y() = y;
        continue;
      }
      const Vec2 motion = dir * Vec2(-std::sin(theta0), std::cos(theta0));
      const auto progress = [&](double theta) { return wrap(dir < 0 ? theta0 - theta : theta - theta0); };
      double tBest = span;
      int event = -2;  // -2 none, -1 floor, -3 wall, >= 0 disc
      const auto consider = [&](double theta, int what) {
        double t = progress(theta);
        if (t > 2 * kPi - 1e-12) t = 0.0;
        if (t > 1e-12 && t < tBest) {
          tBest = t;
          event = what;
        }
      };
      const double reach = R + r + spec.rMax;
      grid.forBox(c.x() - reach, c.x() + reach, c.y() - reach, c.y() + reach, [&](int m) {
        if (m == pivot) return;
        const Vec2 d = pos[m] - c;
        const double dist = d.norm();
        const double R2 = r + rad[m];
        if (dist > R + R2 || dist < std::abs(R - R2) || dist == 0) return;
        if ((p - pos[m]).norm() <= R2 * (1 + 1e-12) && motion.dot(pos[m] - p) > 0) {
          tBest = 0.0;  // touching it already and rolling into it
          event = m;
          return;
        }
        const double a = (R * R - R2 * R2 + dist * dist) / (2 * dist);
        const double beta = std::acos(std::clamp(a / R, -1.0, 1.0));
        const double phi = std::atan2(d.y(), d.x());
        consider(phi + beta, m);
        consider(phi - beta, m);
      });
      if (std::abs((r - c.y()) / R) <= 1) {  // floor y = r
        const double s = std::asin((r - c.y()) / R);
        consider(s, -1);
        consider(kPi - s, -1);
      }
      for (double xw : {r, W - r})
        if (std::abs((xw - c.x()) / R) <= 1) {
          const double a = std::acos((xw - c.x()) / R);
          consider(a, -3);
          consider(-a, -3);
        }
      const double theta = dir < 0 ? theta0 - tBest : theta0 + tBest;
      p = c + R * Vec2(std::cos(theta), std::sin(theta));
      if (event == -2) {  // rolled off the side of the pivot: fall
        std::tie(y, pivot) = fall(p.x(), p.y(), r);
        p.y() = y;
        continue;
      }
      if (event == -1 || event == -3) break;  // floor, or a side wall opposite the pivot: at rest
      const double xa = c.x(), xb = pos[event].x();
      if (p.x() > std::min(xa, xb) && p.x() < std::max(xa, xb)) break;  // cradled by two supports
      pivot = event;
    }
    p.y() = std::max(p.y(), r);
    p.x() = std::clamp(p.x(), r, W - r);
    place(p, r);
  }
};

}  // namespace

double UniformRandom::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

std::vector<Disc> depositDiscs(const DepositionSpec& spec) {
  Deposit dep(spec);
  UniformRandom rnd(spec.seed);
  for (int i = 0; i < spec.count; ++i) {
    const double r = spec.rMin + (spec.rMax - spec.rMin) * rnd.next();
    const double x = r + (spec.width - 2 * r) * rnd.next();
    dep.drop(x, r);
  }
  std::vector<Disc> discs(spec.count);
  for (int i = 0; i < spec.count; ++i) {
    Disc& d = discs[i];
    d.id = i;
    d.pos = dep.pos[i];
    d.radius = dep.rad[i];
    d.mass = spec.density * kPi * d.radius * d.radius;
    d.inertia = 0.5 * d.mass * d.radius * d.radius;
    d.frictionAngle = spec.frictionAngle;
  }
  return discs;
}

Scene depositedBox(const DepositionSpec& spec) {
  Scene scene;
  scene.discs = depositDiscs(spec);
  const int n = spec.count;
  const auto wall = [&](int id, Vec2 point, Vec2 normal) {
    Wall w;
    w.id = id;
    w.point = point;
    w.normal = normal;
    w.frictionAngle = spec.frictionAngle;
    scene.walls.push_back(w);
  };
  wall(n, Vec2(0, 0), Vec2(0, 1));
  wall(n + 1, Vec2(0, 0), Vec2(1, 0));
  wall(n + 2, Vec2(spec.width, 0), Vec2(-1, 0));
  return scene;
}

double porosity(const std::vector<Disc>& discs, double width, double height) {
  // Area of each disc inside the horizontal band y < height (the side walls bound every disc): circular
  // segment formula.
  double solid = 0.0;
  for (const Disc& d : discs) {
    const double r = d.radius;
    const double h = std::clamp(height - (d.pos.y() - r), 0.0, 2 * r);  // depth of the disc below the line
    solid += r * r * std::acos((r - h) / r) - (r - h) * std::sqrt(std::max(0.0, 2 * r * h - h * h));
  }
  return 1.0 - solid / (width * height);
}

}  // namespace gcd
