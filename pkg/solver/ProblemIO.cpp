#include "solver/ProblemIO.hpp"

#include "InputError.hpp"
#include "solver/SecondOrderCone.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

namespace gcd {
namespace {

using Json = nlohmann::json;

// Orthant entries of at most this many rows are kept as one block (a contact's rows, as the assembler
// writes them); longer ones are split into one block per row.
constexpr int kMaxOrthantBlockRows = 8;

// A small streaming writer: 17 significant digits, so that every double reads back exactly.
class Writer {
 public:
  explicit Writer(const std::string& path) : file_(std::fopen(path.c_str(), "w"), &std::fclose) {
    if (!file_) throw std::runtime_error("cannot write " + path);
  }
  void raw(const char* text) { std::fputs(text, file_.get()); }
  void key(const char* name) {
    separate();
    std::fprintf(file_.get(), "\"%s\":", name);
    pendingValue_ = true;
  }
  void number(double v) {
    separate();
    std::fprintf(file_.get(), "%.17g", v);
  }
  void integer(long v) {
    separate();
    std::fprintf(file_.get(), "%ld", v);
  }
  void boolean(bool v) {
    separate();
    raw(v ? "true" : "false");
  }
  void string(const char* v) {
    separate();
    std::fprintf(file_.get(), "\"%s\"", v);
  }
  void open(char bracket) {
    separate();
    std::fputc(bracket, file_.get());
    first_ = true;
  }
  void close(char bracket) {
    std::fputc(bracket, file_.get());
    first_ = false;
  }
  template <class Container>
  void numbers(const char* name, const Container& values) {
    key(name);
    open('[');
    for (const auto v : values) number(v);
    close(']');
  }
  template <class Container>
  void integers(const char* name, const Container& values) {
    key(name);
    open('[');
    for (const auto v : values) integer(v);
    close(']');
  }

 private:
  void separate() {
    if (pendingValue_) {
      pendingValue_ = false;
      return;
    }
    if (!first_) raw(",");
    first_ = false;
  }
  std::unique_ptr<FILE, int (*)(FILE*)> file_;
  bool first_ = true;
  bool pendingValue_ = false;
};

struct Triplets {
  std::vector<long> rows, cols;
  std::vector<double> vals;
  void add(long r, long c, double v) {
    rows.push_back(r);
    cols.push_back(c);
    vals.push_back(v);
  }
};

void writeTriplets(Writer& w, const char* name, const Triplets& t, long m = -1) {
  w.key(name);
  w.open('{');
  w.integers("rows", t.rows);
  w.integers("cols", t.cols);
  w.numbers("vals", t.vals);
  if (m >= 0) {
    w.key("m");
    w.integer(m);
  }
  w.close('}');
}

// The solver settings a file may hold besides "tolerance" (ranges are checked by validate()).
struct Setting {
  const char* name;
  double SolverSettings::*real = nullptr;
  int SolverSettings::*integer = nullptr;
  bool SolverSettings::*flag = nullptr;
};
const Setting kSettings[] = {
    {"acceptableTolerance", &SolverSettings::acceptableTolerance},
    {"maxIterations", nullptr, &SolverSettings::maxIterations},
    {"stallIterations", nullptr, &SolverSettings::stallIterations},
    {"stepFraction", &SolverSettings::stepFraction},
    {"regularization", &SolverSettings::regularization},
    {"dualRegularization", &SolverSettings::dualRegularization},
    {"predictorCorrector", nullptr, nullptr, &SolverSettings::predictorCorrector},
    {"centralityCorrectors", nullptr, &SolverSettings::centralityCorrectors},
    {"divergenceBound", &SolverSettings::divergenceBound},
};

void writeLoadLevel(Writer& w, double loadLevel) {
  if (loadLevel <= 0) return;
  w.key("load_level");
  w.number(loadLevel);
}

void writeSettings(Writer& w, const SolverSettings& s) {
  w.key("tolerance");
  w.number(s.tolerance);
  w.key("settings");
  w.open('{');
  for (const Setting& k : kSettings) {
    w.key(k.name);
    if (k.real) w.number(s.*k.real);
    else if (k.integer) w.integer(s.*k.integer);
    else w.boolean(s.*k.flag);
  }
  w.close('}');
}

// H's upper triangle: the diagonal (non-zero entries) and the off-diagonal part, column by column.
Triplets hessian(const Eigen::VectorXd& h, const SparseUpper& upper) {
  Triplets t;
  const int n = static_cast<int>(h.size());
  for (int j = 0; j < n; ++j) {
    for (int k = upper.empty() ? 0 : upper.colStart[j]; !upper.empty() && k < upper.colStart[j + 1]; ++k)
      t.add(upper.rows[k], j, upper.values[k]);
    if (h[j] != 0.0) t.add(j, j, h[j]);
  }
  return t;
}

// ---- reading

[[noreturn]] void fail(const std::string& what) { throw InputError("problem file: " + what); }

const Json& field(const Json& j, const char* name) {
  if (!j.is_object() || !j.contains(name)) fail(std::string("missing field \"") + name + "\"");
  return j.at(name);
}

double toNumber(const Json& v, const std::string& where) {
  if (!v.is_number()) fail(where + " must be a number");
  return v.get<double>();
}

long toInteger(const Json& v, const std::string& where, long lo, long hi) {
  if (!v.is_number_integer()) fail(where + " must be an integer");
  const long x = v.get<long>();
  if (x < lo || x > hi)
    fail(where + " = " + std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

std::vector<double> numbers(const Json& j, const char* name, long size) {
  const Json& a = field(j, name);
  if (!a.is_array()) fail(std::string("\"") + name + "\" must be an array");
  if (size >= 0 && static_cast<long>(a.size()) != size)
    fail(std::string("\"") + name + "\" has " + std::to_string(a.size()) + " entries, expected " + std::to_string(size));
  std::vector<double> out;
  out.reserve(a.size());
  for (size_t k = 0; k < a.size(); ++k) out.push_back(toNumber(a[k], std::string(name) + "[" + std::to_string(k) + "]"));
  return out;
}

std::vector<long> integers(const Json& j, const char* name, long size, long lo, long hi) {
  const Json& a = field(j, name);
  if (!a.is_array()) fail(std::string("\"") + name + "\" must be an array");
  if (size >= 0 && static_cast<long>(a.size()) != size)
    fail(std::string("\"") + name + "\" has " + std::to_string(a.size()) + " entries, expected " + std::to_string(size));
  std::vector<long> out;
  out.reserve(a.size());
  for (size_t k = 0; k < a.size(); ++k)
    out.push_back(toInteger(a[k], std::string(name) + "[" + std::to_string(k) + "]", lo, hi));
  return out;
}

Triplets readTriplets(const Json& j, const char* name, long rows, long cols) {
  const Json& t = field(j, name);
  const std::string where = std::string(name) + ".";
  Triplets out;
  out.vals = numbers(t, "vals", -1);
  const long nnz = static_cast<long>(out.vals.size());
  try {
    out.rows = integers(t, "rows", nnz, 0, rows - 1);
    out.cols = integers(t, "cols", nnz, 0, cols - 1);
  } catch (const InputError& e) {
    fail(where + std::string(e.what()).substr(std::string("problem file: ").size()));
  }
  return out;
}

SolverSettings readSettings(const Json& j) {
  SolverSettings s;
  if (j.contains("tolerance")) s.tolerance = toNumber(j.at("tolerance"), "tolerance");
  if (!j.contains("settings")) return s;
  const Json& o = j.at("settings");
  if (!o.is_object()) fail("\"settings\" must be an object");
  for (auto it = o.begin(); it != o.end(); ++it) {
    const std::string where = "settings." + it.key();
    const Setting* k = std::find_if(std::begin(kSettings), std::end(kSettings),
                                    [&](const Setting& e) { return it.key() == e.name; });
    if (k == std::end(kSettings)) fail("unknown setting \"" + it.key() + "\"");
    if (k->real) {
      s.*k->real = toNumber(it.value(), where);
    } else if (k->integer) {
      s.*k->integer = static_cast<int>(toInteger(it.value(), where, -(1L << 30), 1L << 30));
    } else {
      if (!it.value().is_boolean()) fail(where + " must be true or false");
      s.*k->flag = it.value().get<bool>();
    }
  }
  return s;
}

Eigen::VectorXd toVector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void readHessian(const Json& j, int n, Eigen::VectorXd& diagonal, SparseUpper& upper) {
  if (!j.contains("H")) return;
  const Triplets h = readTriplets(j, "H", n, n);
  std::vector<int> rows, cols;
  std::vector<double> vals;
  for (size_t k = 0; k < h.vals.size(); ++k) {
    if (h.rows[k] > h.cols[k])
      fail("H holds the upper triangle only: entry " + std::to_string(k) + " is at row " + std::to_string(h.rows[k]) +
           " > column " + std::to_string(h.cols[k]));
    if (h.rows[k] == h.cols[k]) {
      diagonal[h.rows[k]] += h.vals[k];
    } else {
      rows.push_back(static_cast<int>(h.rows[k]));
      cols.push_back(static_cast<int>(h.cols[k]));
      vals.push_back(h.vals[k]);
    }
  }
  if (!rows.empty()) upper = SparseUpper::fromTriplets(n, rows, cols, vals);
}

// ConicProblem::loadLevel / LcpProblem::loadLevel: optional, >= 0 (absent: 0, the largest entry of f instead).
double readLoadLevel(const Json& j) {
  if (!j.contains("load_level")) return 0.0;
  const double v = toNumber(j.at("load_level"), "load_level");
  if (!(v >= 0) || !std::isfinite(v)) fail("\"load_level\" must be a finite number >= 0");
  return v;
}

void readConic(const Json& j, StoredProblem& out) {
  ConicProblem& pb = out.conic;
  const int n = static_cast<int>(toInteger(field(j, "n"), "n", 0, 1L << 30));
  pb.reset(n);
  readHessian(j, n, pb.H, pb.Hupper);
  pb.f = toVector(numbers(j, "f", n));
  pb.loadLevel = readLoadLevel(j);
  const Json& a = field(j, "A");
  const long m = toInteger(field(a, "m"), "A.m", 0, 1L << 30);
  const Triplets t = readTriplets(j, "A", m, n);
  const std::vector<double> g = numbers(j, "g", m);
  // Entries grouped by row, in the order they appear.
  std::vector<long> start(static_cast<size_t>(m) + 1, 0), order(t.vals.size());
  for (long r : t.rows) ++start[r + 1];
  for (long r = 0; r < m; ++r) start[r + 1] += start[r];
  {
    std::vector<long> fill(start.begin(), start.end() - 1);
    for (size_t k = 0; k < t.vals.size(); ++k) order[fill[t.rows[k]]++] = static_cast<long>(k);
  }
  const Json& cones = field(j, "cones");
  if (!cones.is_array()) fail("\"cones\" must be an array");
  long row = 0;
  std::vector<int> dofs, position(static_cast<size_t>(n), -1);
  std::vector<double> values;
  const auto addBlock = [&](ConeKind kind, long r0, long r1) {
    dofs.clear();
    for (long r = r0; r < r1; ++r)
      for (long e = start[r]; e < start[r + 1]; ++e) {
        const long c = t.cols[order[e]];
        if (position[c] < 0) {
          position[c] = static_cast<int>(dofs.size());
          dofs.push_back(static_cast<int>(c));
        }
      }
    const int nd = static_cast<int>(dofs.size());
    values.assign(static_cast<size_t>(r1 - r0) * nd, 0.0);
    for (long r = r0; r < r1; ++r)
      for (long e = start[r]; e < start[r + 1]; ++e)
        values[(r - r0) * nd + position[t.cols[order[e]]]] += t.vals[order[e]];
    for (int d : dofs) position[d] = -1;
    if (kind == ConeKind::SecondOrderCone && nd > SecondOrderCone::kMaxDofs)
      fail("the second-order cone at rows " + std::to_string(r0) + ".." + std::to_string(r1 - 1) + " touches " +
           std::to_string(nd) + " unknowns, at most " + std::to_string(SecondOrderCone::kMaxDofs) + " are supported");
    pb.addBlock(kind, dofs.data(), nd, values.data(), g.data() + r0, static_cast<int>(r1 - r0));
  };
  for (size_t k = 0; k < cones.size(); ++k) {
    const std::string where = "cones[" + std::to_string(k) + "]";
    const Json& c = cones[k];
    const Json& kind = field(c, "kind");
    const long size = toInteger(field(c, "size"), where + ".size", 1, m - row);
    if (!kind.is_string()) fail(where + ".kind must be a string");
    const std::string name = kind.get<std::string>();
    if (name == "soc") {
      if (size < 2 || size > SecondOrderCone::kMaxSize)
        fail(where + ".size = " + std::to_string(size) + " is outside [2, " +
             std::to_string(SecondOrderCone::kMaxSize) + "] for a second-order cone");
      addBlock(ConeKind::SecondOrderCone, row, row + size);
    } else if (name != "orthant") {
      fail(where + ".kind = \"" + name + "\" is not one of \"orthant\", \"soc\"");
    } else if (size <= kMaxOrthantBlockRows) {
      addBlock(ConeKind::Orthant, row, row + size);
    } else {
      for (long r = row; r < row + size; ++r) addBlock(ConeKind::Orthant, r, r + 1);
    }
    row += size;
  }
  if (row != m) fail("the cones cover " + std::to_string(row) + " rows, A has " + std::to_string(m));
}

void readLcp(const Json& j, StoredProblem& out) {
  LcpProblem& pb = out.lcp;
  out.forceForm = true;
  const int n = static_cast<int>(toInteger(field(j, "n"), "n", 0, 1L << 30));
  pb.reset(n);
  readHessian(j, n, pb.H, pb.Hupper);
  pb.f = toVector(numbers(j, "f", n));
  pb.loadLevel = readLoadLevel(j);
  const Json& blocks = field(j, "blocks");
  if (!blocks.is_array()) fail("\"blocks\" must be an array");
  std::vector<double> compliance;  // per force component, all blocks
  bool anyCompliance = false;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const Json& o = blocks[b];
    const std::string where = "blocks[" + std::to_string(b) + "]";
    try {
      const std::vector<long> d = integers(o, "dofs", -1, 0, n - 1);
      const std::vector<double> c = numbers(o, "c", -1);
      const long k = static_cast<long>(c.size());
      const long r = toInteger(field(o, "rows"), "rows", 1, 64);
      if (static_cast<long>(d.size()) > LcpProblem::kMaxDofs)
        fail("\"dofs\" has " + std::to_string(d.size()) + " unknowns, at most " +
             std::to_string(LcpProblem::kMaxDofs) + " are supported");
      if (k < 1 || k > LcpProblem::kMaxForces || k == 4)
        fail("\"c\" has " + std::to_string(k) + " force components, expected 1, 2, 3 or 5");
      const std::vector<double> B = numbers(o, "B", k * static_cast<long>(d.size()));
      const std::vector<double> phi = numbers(o, "phi", k * r), psi = numbers(o, "psi", k * r);
      const std::vector<int> dofs(d.begin(), d.end());
      // optional: the sizes of the second-order cones the first rows form (absent: none)
      std::vector<int> cones;
      long coneRows = 0;
      if (o.contains("cones"))
        for (long size : integers(o, "cones", -1, 2, LcpProblem::kMaxConeRows)) {
          cones.push_back(static_cast<int>(size));
          coneRows += size;
        }
      if ((k >= 3 || !cones.empty()) && r > LcpProblem::kMaxRows3)
        fail("\"rows\" is " + std::to_string(r) + ", at most " + std::to_string(LcpProblem::kMaxRows3) +
             " for a block of three or more force components or with cones");
      if (coneRows > r) fail("\"cones\" hold " + std::to_string(coneRows) + " rows, more than \"rows\"");
      try {
        pb.addBlock(dofs.data(), static_cast<int>(dofs.size()), B.data(), c.data(), static_cast<int>(k),
                    phi.data(), psi.data(), static_cast<int>(r), cones);
      } catch (const std::invalid_argument& e) {
        fail(std::string(e.what()).substr(std::string("LcpProblem::addBlock: ").size()));
      }
      // optional, k values >= 0; a block without it is rigid
      const std::vector<double> R =
          o.contains("compliance") ? numbers(o, "compliance", k) : std::vector<double>(k, 0.0);
      for (double v : R)
        if (!(v >= 0)) fail("\"compliance\" must be >= 0");
      anyCompliance = anyCompliance || o.contains("compliance");
      compliance.insert(compliance.end(), R.begin(), R.end());
    } catch (const InputError& e) {
      fail(where + ": " + std::string(e.what()).substr(std::string("problem file: ").size()));
    }
  }
  if (anyCompliance) pb.compliance = toVector(compliance);
}

}  // namespace

void writeProblem(const std::string& path, const ConicProblem& pb, const SolverSettings& settings) {
  Writer w(path);
  w.open('{');
  w.key("n");
  w.integer(pb.n);
  writeTriplets(w, "H", hessian(pb.H, pb.Hupper));
  w.numbers("f", pb.f);
  writeLoadLevel(w, pb.loadLevel);
  Triplets a;
  for (int b = 0; b < pb.blocks(); ++b) {
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b];
    const double* v = &pb.values[pb.valueStart[b]];
    for (int r = pb.rowStart[b]; r < pb.rowStart[b + 1]; ++r)
      for (int k = 0; k < nd; ++k) a.add(r, pb.dofs[pb.dofStart[b] + k], *v++);
  }
  writeTriplets(w, "A", a, pb.rows());
  w.numbers("g", pb.g);
  w.key("cones");
  w.open('[');
  for (int b = 0; b < pb.blocks(); ++b) {
    w.open('{');
    w.key("kind");
    w.string(toString(pb.cone[b]));
    w.key("size");
    w.integer(pb.rowStart[b + 1] - pb.rowStart[b]);
    w.close('}');
  }
  w.close(']');
  writeSettings(w, settings);
  w.close('}');
  w.raw("\n");
}

void writeProblem(const std::string& path, const LcpProblem& pb, const SolverSettings& settings) {
  Writer w(path);
  w.open('{');
  w.key("form");
  w.string("lcp");
  w.key("n");
  w.integer(pb.n);
  writeTriplets(w, "H", hessian(pb.H, pb.Hupper));
  w.numbers("f", pb.f);
  writeLoadLevel(w, pb.loadLevel);
  w.key("blocks");
  w.open('[');
  for (int b = 0; b < pb.blocks(); ++b) {
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b], k = pb.kinStart[b + 1] - pb.kinStart[b];
    const int r = pb.rowStart[b + 1] - pb.rowStart[b];
    const auto slice = [](const std::vector<double>& v, int start, int count) {
      return std::vector<double>(v.begin() + start, v.begin() + start + count);
    };
    w.open('{');
    w.integers("dofs", std::vector<int>(pb.dofs.begin() + pb.dofStart[b], pb.dofs.begin() + pb.dofStart[b] + nd));
    w.numbers("B", slice(pb.kin, pb.kinValueStart[b], k * nd));
    w.numbers("c", pb.c.segment(pb.kinStart[b], k));
    w.key("rows");
    w.integer(r);
    w.numbers("phi", slice(pb.phi, pb.flowValueStart[b], k * r));
    w.numbers("psi", slice(pb.psi, pb.flowValueStart[b], k * r));
    if (pb.coneStart[b + 1] > pb.coneStart[b])
      w.integers("cones", std::vector<int>(pb.coneSizes.begin() + pb.coneStart[b],
                                           pb.coneSizes.begin() + pb.coneStart[b + 1]));
    if (pb.compliance.size() > 0) w.numbers("compliance", pb.compliance.segment(pb.kinStart[b], k));
    w.close('}');
  }
  w.close(']');
  writeSettings(w, settings);
  w.close('}');
  w.raw("\n");
}

StoredProblem readProblem(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("problem file: cannot read " + path);
  Json j;
  try {
    in >> j;
  } catch (const Json::exception& e) {
    throw InputError("problem file " + path + ": not valid JSON (" + e.what() + ")");
  }
  StoredProblem out;
  try {
    const std::string form = j.contains("form") ? j.at("form").get<std::string>() : "conic";
    if (form == "lcp") readLcp(j, out);
    else if (form == "conic") readConic(j, out);
    else fail("form = \"" + form + "\" is not one of \"conic\", \"lcp\"");
    out.settings = readSettings(j);
    validate(out.settings);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (" + path + ")");
  } catch (const Json::exception& e) {
    throw InputError("problem file " + path + ": " + e.what());
  }
  return out;
}

StoredSolve solveStored(const StoredProblem& stored) {
  InteriorPointSolver solver(stored.settings);
  StoredSolve out;
  if (stored.forceForm) {
    out.info = solver.solve(stored.lcp, out.lcp);
    out.objective = stored.lcp.objective(out.lcp.y);
  } else {
    out.info = solver.solve(stored.conic, out.conic);
    out.objective = stored.conic.objective(out.conic.y);
  }
  return out;
}

void writeSolution(const std::string& path, const Eigen::VectorXd& y, const Eigen::VectorXd& z) {
  Writer w(path);
  w.open('{');
  w.numbers("y", y);
  w.numbers("z", z);
  w.close('}');
  w.raw("\n");
}

void writeSolution(const std::string& path, const Eigen::VectorXd& y, const Eigen::VectorXd& sigma,
                   const Eigen::VectorXd& z, const Eigen::VectorXd& kappa) {
  Writer w(path);
  w.open('{');
  w.numbers("y", y);
  w.numbers("sigma", sigma);
  w.numbers("z", z);
  w.numbers("kappa", kappa);
  w.close('}');
  w.raw("\n");
}

}  // namespace gcd
