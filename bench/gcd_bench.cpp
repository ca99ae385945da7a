// gcd-bench: one dynamic step of a settled polydisperse packing (d_max/d_min = 2.3) in a box under gravity,
// dt = 0.04 sqrt(h/g). Prints one JSON line per size, with the step's optimality conditions checked from the
// reported forces (kkt_*: StepCheck.hpp; for --dilation, penetration and complementarity are FlowRuleCheck's
// ν-rule penetration and flow-rule residual; null for a step taken in substeps) and the process's peak
// resident memory (of the whole run so far: later sizes include earlier ones). Not a test: its figures go into issue notes.
//
//   gcd-bench                 1,500 and 26,000 discs
//   gcd-bench --particles N   one size
//   gcd-bench --dimension 3   spheres (sequential deposition in a box about as high as wide), by default
//                             1,000 and 5,000 of them
//   --ordering auto|amd|metis|nesdis: the fill-reducing ordering (CHOLMOD's, the supernodal LU's)
//   --cholesky auto|multifrontal|cholmod: the conic programs' Cholesky
//   --lu supernodal|klu|umfpack: the force form's LU (non-associated steps)
//   --centrality-correctors K: Gondzio correctors per iteration (SolverSettings::centralityCorrectors)
//   --pair-search auto|triangulation|grid: the search of potential grain pairs (ContactSettings::pairSearch)
//   --reuse-ordering: with --steps K, a later step whose pattern changed is analysed on the earlier step's
//                fill-reducing ordering (SolverSettings::reuseOrdering; by default a new ordering)
//   --warm-up: before the timed step(s), steps of another deposit of the same size (seed + 1) with the same
//                engine, discarded, for at least kWarmUpSeconds: the timed step then finds the process, its
//                memory and the engine's buffers as a step in the middle of a run does (its pattern new, so
//                analysed afresh). The first step of a process also pays for touching its memory for the first
//                time (page_faults), and for its first 0.1 s OpenBLAS's idle worker threads spin on the other
//                core (OpenBLAS's thread timeout, 2^28 cycles) beside gcd's second thread.
//   --threads N: threads of gcd's own factorisations (SolverSettings::threads; 0, the default, follows
//                OpenMP's thread count; the JSON prints the threads taken)
//   options: --triangulation regular|delaunay, --steps K (K steps, figures of the last), --seed S,
//            --dilation NU (non-associated sliding: the force form with a sparse LU), --tangential-compliance EPS,
//            --load-length-factor K (StepSettings::loadLengthFactor: the length unit of a short step),
//            --rolling-resistance ETA (every disc or sphere and wall, docs/formulation.md "Rolling resistance"),
//            --split-almost-solved L (StepSettings::splitAlmostSolved: levels of halves tried for an AlmostSolved step),
//            --release-jams R (StepSettings::releaseJams: rounds of softened springs at jammed contacts),
//            --program-reach R (ContactSettings::programReach: the reserve; at least absoluteReach, 0.5: none),
//            --dt SECONDS (instead of 0.04 sqrt(h/g), which grows with the box: the same dt at every size
//            separates the effect of size from that of a longer step),
//            --export DIR (writes the program of every solve to DIR/bench-N.json, -stepK with --steps, docs/problem-format.md)
#include "OrderingOption.hpp"
#include "ContactDynamics.hpp"
#include "InputError.hpp"
#include "SphereDynamics.hpp"
#include "StepCheck.hpp"
#include "util/Packing.hpp"
#include "util/SpherePacking.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <sys/resource.h>

namespace {

struct Options {
  std::vector<int> sizes;
  int dimension = 2;
  gcd::Ordering ordering = gcd::Ordering::Auto;
  gcd::ForceFormLu lu = gcd::ForceFormLu::Supernodal;
  gcd::ConicCholesky cholesky = gcd::ConicCholesky::Auto;
  int threads = 0;  // SolverSettings::threads: 0 follows OpenMP's thread count
  bool reuseOrdering = false;
  gcd::PairSearch pairSearch = gcd::PairSearch::Auto;
  int centralityCorrectors = gcd::SolverSettings{}.centralityCorrectors;
  gcd::TriangulationKind triangulation = gcd::TriangulationKind::Regular;
  int steps = 1;
  bool warmUp = false;
  unsigned long seed = 7;
  double dilation = -1.0;
  double tangentialCompliance = gcd::StepSettings{}.tangentialCompliance;
  double loadLengthFactor = gcd::StepSettings{}.loadLengthFactor;
  double rollingResistance = 0.0;
  int splitAlmostSolved = gcd::StepSettings{}.splitAlmostSolved;
  int releaseJams = gcd::StepSettings{}.releaseJams;
  double programReach = gcd::ContactSettings{}.programReach;
  double dt = 0.0;  ///< seconds; 0: 0.04 sqrt(h/g)
  std::string exportDirectory;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    const auto value = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "gcd-bench: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    // The next argument as an integer in [lo, hi], or exit naming the range.
    const auto integer = [&](const char* option, int lo, int hi) {
      const int v = std::atoi(value().c_str());
      if (v < lo || v > hi) {
        std::fprintf(stderr, "gcd-bench: %s must be %d to %d\n", option, lo, hi);
        std::exit(2);
      }
      return v;
    };
    // `field` = the value of the option's table named by the next argument, or exit naming the choices.
    const auto choose = [&](const char* option, const auto& table, auto& field) {
      const auto v = gcd::bench::parseChoice(table, value());
      if (!v) {
        std::fprintf(stderr, "gcd-bench: %s must be %s\n", option, gcd::bench::choiceList(table).c_str());
        std::exit(2);
      }
      field = *v;
    };
    if (arg == "--particles") {
      o.sizes = {std::atoi(value().c_str())};
    } else if (arg == "--triangulation") {
      const std::string v = value();
      o.triangulation = v == "delaunay" ? gcd::TriangulationKind::Delaunay : gcd::TriangulationKind::Regular;
    } else if (arg == "--steps") {
      o.steps = std::max(1, std::atoi(value().c_str()));
    } else if (arg == "--seed") {
      o.seed = std::strtoul(value().c_str(), nullptr, 10);
    } else if (arg == "--dilation") {
      o.dilation = std::atof(value().c_str());
    } else if (arg == "--tangential-compliance") {
      o.tangentialCompliance = std::atof(value().c_str());
    } else if (arg == "--load-length-factor") {
      o.loadLengthFactor = std::atof(value().c_str());
    } else if (arg == "--rolling-resistance") {
      o.rollingResistance = std::atof(value().c_str());
    } else if (arg == "--split-almost-solved") {
      o.splitAlmostSolved = std::atoi(value().c_str());
    } else if (arg == "--release-jams") {
      o.releaseJams = std::atoi(value().c_str());
    } else if (arg == "--program-reach") {
      o.programReach = std::atof(value().c_str());
    } else if (arg == "--dimension") {
      o.dimension = std::atoi(value().c_str());
      if (o.dimension != 2 && o.dimension != 3) {
        std::fprintf(stderr, "gcd-bench: --dimension must be 2 or 3\n");
        std::exit(2);
      }
    } else if (arg == "--ordering") {
      choose("--ordering", gcd::bench::kOrderings, o.ordering);
    } else if (arg == "--centrality-correctors") {
      o.centralityCorrectors = integer("--centrality-correctors", 0, 10);
    } else if (arg == "--pair-search") {
      choose("--pair-search", gcd::bench::kPairSearches, o.pairSearch);
    } else if (arg == "--warm-up") {
      o.warmUp = true;
    } else if (arg == "--reuse-ordering") {
      o.reuseOrdering = true;
    } else if (arg == "--threads") {
      o.threads = integer("--threads", 0, 64);
    } else if (arg == "--cholesky") {
      choose("--cholesky", gcd::bench::kConicCholeskys, o.cholesky);
    } else if (arg == "--lu") {
      choose("--lu", gcd::bench::kForceFormLus, o.lu);
    } else if (arg == "--dt") {
      o.dt = std::atof(value().c_str());
      if (!(o.dt > 0)) {
        std::fprintf(stderr, "gcd-bench: --dt must be > 0 (seconds)\n");
        std::exit(2);
      }
    } else if (arg == "--export") {
      o.exportDirectory = value();
    } else {
      std::fprintf(stderr, "usage: gcd-bench [--particles N] [--triangulation regular|delaunay] [--steps K] "
                           "[--seed S] [--dilation NU] [--tangential-compliance EPS] [--load-length-factor K] [--rolling-resistance ETA] [--split-almost-solved L] [--release-jams R] [--program-reach R] [--dt SECONDS] [--export DIR] [--dimension 2|3] [--ordering auto|amd|metis|nesdis] [--cholesky auto|multifrontal|cholmod] [--lu supernodal|klu|umfpack] [--centrality-correctors K] [--pair-search auto|triangulation|grid] [--reuse-ordering] [--warm-up] [--threads N]\n");
      std::exit(2);
    }
  }
  if (o.sizes.empty()) o.sizes = o.dimension == 2 ? std::vector<int>{1500, 26000} : std::vector<int>{1000, 5000};
  for (int n : o.sizes)
    if (n < 3) {
      std::fprintf(stderr, "gcd-bench: --particles must be >= 3\n");
      std::exit(2);
    }
  return o;
}

// The step's optimality conditions checked from the scene and the reported forces alone (StepCheck.hpp):
// equilibrium, cone, penetration and complementarity. A non-associated step dilates by nu |slip|, not mu
// |slip|: its penetration and flow-rule residual come from FlowRuleCheck (StepResult).
struct Check {
  double equilibrium, cone, penetration, complementarity;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class Report, class Result>
Check check(const Report& k, const Result& r, bool associated) {
  // A step taken in substeps is not one step of dt from the scene it started from: nothing to check (NaN,
  // printed as null); nor is an unsolved one.
  if (r.substeps > 1 || !r.solved()) return {kNaN, kNaN, kNaN, kNaN};
  if (associated) return {k.equilibrium, k.cone, k.penetration, k.complementarity};
  return {k.equilibrium, k.cone, r.penetration, r.flowRuleResidual};
}

// %.3e of a value, or null for NaN (JSON has no NaN).
std::string jsonNumber(double v) {
  if (std::isnan(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

rusage selfUsage() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u;
}

// Minor page faults of the process so far (the first touch of each page of newly mapped memory).
long minorFaults() { return selfUsage().ru_minflt; }

double peakRssMb() { return selfUsage().ru_maxrss / 1024.0; }  // kB on Linux

// The JSON line of one size (2D StepResult or 3D SphereStepResult).
template <class Result>
void print(int n, const Options& opt, const Result& r, const Check& kkt, double porosity, double prepSeconds,
           double dt, long pageFaults) {
  const double perFactor = r.solve.factorizations ? r.solve.factorizationSeconds / r.solve.factorizations : 0;
  std::printf(
      "{\"particles\": %d, \"dimension\": %d, \"active_contacts\": %d, \"potential_contacts\": %d, "
      "\"ipm_iterations\": %d, \"step_seconds\": %.6f, \"factorizations\": %d, \"factorization_seconds\": %.6f, "
      "\"assembly_seconds\": %.6f, \"status\": \"%s\", \"contact_seconds\": %.6f, \"analyse_seconds\": %.6f, "
      "\"all_factorizations_seconds\": %.6f, \"solve_seconds\": %.6f, \"factor_nnz\": %ld, "
      "\"step_over_factorization\": %.2f, \"residual\": %.3e, \"non_edge_pairs\": %ld, "
      "\"triangulation\": \"%s\", \"ordering\": \"%s\", \"cholesky\": \"%s\", \"lu\": \"%s\", \"threads\": %d, \"porosity\": %.4f, \"packing_seconds\": %.3f, "
      "\"dt\": %.6g, \"dilation\": %g, \"tangential_compliance\": %g, \"rolling_resistance\": %g, "
      "\"flow_rule_residual\": %.3e, \"linear_solves\": %d, \"substitution_seconds\": %.6f, "
      "\"iterations\": %d, \"peak_rss_mb\": %.1f, \"kkt_equilibrium\": %s, \"kkt_cone\": %s, "
      "\"kkt_penetration\": %s, \"kkt_complementarity\": %s, \"substeps\": %d, \"added_contacts\": %d, \"reserve_contacts\": %d, \"reserve_added\": %d, \"softened_contacts\": %d, \"ordering_kept\": %s, \"pair_search\": \"%s\", "
      "\"warm_up\": %s, \"page_faults\": %ld}\n",
      n, opt.dimension, r.activeContacts, r.potentialContacts, r.solve.iterations, r.stepSeconds,
      r.solve.factorizations, perFactor, r.assemblySeconds, gcd::toString(r.solve.status), r.contactSeconds,
      r.solve.analyseSeconds, r.solve.factorizationSeconds, r.solve.solveSeconds, r.solve.factorNnz,
      perFactor > 0 ? r.stepSeconds / perFactor : 0.0, r.solve.residual, r.nonEdgePairs,
      opt.triangulation == gcd::TriangulationKind::Regular ? "regular" : "delaunay", gcd::bench::choiceName(gcd::bench::kOrderings, opt.ordering),
      gcd::bench::choiceName(gcd::bench::kConicCholeskys, opt.cholesky),
      gcd::bench::choiceName(gcd::bench::kForceFormLus, opt.lu), gcd::factorisationThreads(opt.threads),
      porosity, prepSeconds, dt, opt.dilation, opt.tangentialCompliance, opt.rollingResistance, r.flowRuleResidual,
      r.solve.solves, r.solve.substitutionSeconds, r.solve.iterations, peakRssMb(), jsonNumber(kkt.equilibrium).c_str(),
      jsonNumber(kkt.cone).c_str(), jsonNumber(kkt.penetration).c_str(), jsonNumber(kkt.complementarity).c_str(),
      r.substeps, r.addedContacts, r.reserveContacts, r.reserveAdded, r.solve.softenedContacts, r.solve.orderingKept ? "true" : "false",
      gcd::bench::choiceName(gcd::bench::kPairSearches, opt.pairSearch), opt.warmUp ? "true" : "false", pageFaults);
  std::fflush(stdout);
}

gcd::StepSettings benchSettings(const Options& opt, double h, const gcd::Vec3& down) {
  const double g = 9.81;
  gcd::StepSettings settings;
  settings.gravity = g * down;
  settings.dt = opt.dt > 0 ? opt.dt : 0.04 * std::sqrt(h / g);
  settings.theta = 1.0;
  settings.contacts.triangulation = opt.triangulation;
  settings.dilation = opt.dilation;
  settings.tangentialCompliance = opt.tangentialCompliance;
  settings.loadLengthFactor = opt.loadLengthFactor;
  settings.splitAlmostSolved = opt.splitAlmostSolved;
  settings.releaseJams = opt.releaseJams;
  settings.contacts.programReach = opt.programReach;
  settings.solver.ordering = opt.ordering;
  settings.solver.forceFormLu = opt.lu;
  settings.solver.conicCholesky = opt.cholesky;
  settings.solver.threads = opt.threads;
  settings.solver.reuseOrdering = opt.reuseOrdering;
  settings.contacts.pairSearch = opt.pairSearch;
  settings.solver.centralityCorrectors = opt.centralityCorrectors;
  return settings;
}

std::vector<gcd::Disc>& grains(gcd::Scene& scene) { return scene.discs; }
std::vector<gcd::Sphere>& grains(gcd::SphereScene& scene) { return scene.spheres; }

// The scene with rolling resistance eta on every grain and wall.
template <class Scene>
Scene withRollingResistance(Scene scene, double eta) {
  for (auto& grain : grains(scene)) grain.rollingResistance = eta;
  for (auto& wall : scene.walls) wall.rollingResistance = eta;
  return scene;
}

// Wall time the warm-up steps take at least (--warm-up).
constexpr double kWarmUpSeconds = 0.5;

// opt.steps steps (after the warm-up steps of `warm`, with opt.warmUp); the last one is returned without being
// applied, so that it can be checked against the scene it started from. pageFaults: those of the timed steps.
template <class Dynamics, class Scene>
auto runSteps(const Options& opt, int n, Dynamics& dynamics, Scene& scene, const Scene& warm, long& pageFaults) {
  if (opt.warmUp) {
    dynamics.setExport("", "");
    const auto t0 = std::chrono::steady_clock::now();
    do {
      dynamics.step(warm);
    } while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < kWarmUpSeconds);
  }
  const long faults = minorFaults();
  decltype(dynamics.step(scene)) r;
  for (int k = 0; k < opt.steps; ++k) {
    const std::string stem = "bench-" + std::to_string(n) + (opt.steps > 1 ? "-step" + std::to_string(k) : "");
    dynamics.setExport(opt.exportDirectory, stem);
    r = dynamics.step(scene);
    if (!r.solved() || k + 1 == opt.steps) break;
    Dynamics::apply(r, scene);
  }
  pageFaults = minorFaults() - faults;
  return r;
}

// Every size of opt.sizes: a deposit, its timed step(s), one JSON line.
void benchmark(const Options& opt) {
  for (int n : opt.sizes) {
    const auto tp = std::chrono::steady_clock::now();
    if (opt.dimension == 3) {
      gcd::SphereDepositionSpec spec;
      spec.count = n;
      spec.rMax = 1.15;
      spec.rMin = 0.5;  // d_max / d_min = 2.3
      spec.width = spec.depth = 1.67 * std::cbrt(static_cast<double>(n));  // about as high as wide
      spec.frictionAngle = std::atan(0.5);
      auto deposit = [&](unsigned long seed) {
        spec.seed = seed;
        return withRollingResistance(gcd::depositedSphereBox(spec), opt.rollingResistance);
      };
      gcd::SphereScene scene = deposit(opt.seed);
      const double prepSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
      const gcd::SphereScene warm = opt.warmUp ? deposit(opt.seed + 1) : gcd::SphereScene{};
      double h = 0.0;
      for (const gcd::Sphere& s : scene.spheres) h = std::max(h, s.pos.z() + s.radius);
      const gcd::StepSettings settings = benchSettings(opt, h, gcd::Vec3(0, 0, -1));
      gcd::SphereDynamics dynamics(settings);
      long faults = 0;
      const gcd::SphereStepResult r = runSteps(opt, n, dynamics, scene, warm, faults);
      const Check kkt = check(gcd::checkSphereKkt(scene, settings, r), r, opt.dilation < 0);
      print(n, opt, r, kkt, gcd::spherePorosity(scene.spheres, spec.width, spec.depth, 0.8 * h), prepSeconds, settings.dt,
            faults);
      continue;
    }
    gcd::DepositionSpec spec;
    spec.count = n;
    spec.rMax = 1.15;
    spec.rMin = 0.5;  // d_max / d_min = 2.3
    spec.width = std::sqrt(2.6 * n);
    spec.frictionAngle = std::atan(0.5);
    auto deposit = [&](unsigned long seed) {
      spec.seed = seed;
      return withRollingResistance(gcd::depositedBox(spec), opt.rollingResistance);
    };
    gcd::Scene scene = deposit(opt.seed);
    const double prepSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
    const gcd::Scene warm = opt.warmUp ? deposit(opt.seed + 1) : gcd::Scene{};
    double h = 0.0;
    for (const gcd::Disc& d : scene.discs) h = std::max(h, d.pos.y() + d.radius);
    const gcd::StepSettings settings = benchSettings(opt, h, gcd::Vec3(0, -1, 0));
    gcd::ContactDynamics dynamics(settings);
    long faults = 0;
    const gcd::StepResult r = runSteps(opt, n, dynamics, scene, warm, faults);
    const Check kkt = check(gcd::checkKkt(scene, settings, r), r, opt.dilation < 0);
    print(n, opt, r, kkt, gcd::porosity(scene.discs, spec.width, 0.8 * h), prepSeconds, settings.dt, faults);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  try {
    benchmark(opt);
  } catch (const gcd::InputError& e) {
    std::fprintf(stderr, "gcd-bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
