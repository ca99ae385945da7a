// Stored problems (tests/pkg/solver/problems, made by make_problems.py) replayed through the file format:
// the status, iterations, objective and residual recorded when they were made, and the independent
// reference objective where there is one. Plus the round trip of the format itself.
#include "TestScenes.hpp"

#include "InputError.hpp"
#include "solver/InteriorPointSolver.hpp"
#include "solver/ProblemIO.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace gcd::test {
namespace {

const std::string kDir = GCD_PROBLEM_DIR;

nlohmann::json expectedOutcomes() {
  std::ifstream in(kDir + "/expected.json");
  nlohmann::json j;
  in >> j;
  return j;
}

TEST(StoredProblems, ReplayAsRecorded) {
  const nlohmann::json expected = expectedOutcomes();
  ASSERT_GE(expected.size(), 3u);
  for (auto it = expected.begin(); it != expected.end(); ++it) {
    SCOPED_TRACE(it.key());
    const nlohmann::json& e = it.value();
    StoredProblem stored = readProblem(kDir + "/" + it.key());
    // One thread, as the outcomes were recorded (make_problems.py, OMP_NUM_THREADS=1): with two, the
    // factorisations of the larger programs sum in another order and the last bits differ.
    stored.settings.threads = 1;
    const StoredSolve out = solveStored(stored);
    const SolveInfo& info = out.info;
    EXPECT_EQ(toString(info.status), e.at("status").get<std::string>());
    EXPECT_EQ(info.iterations, e.at("iterations").get<int>());
    EXPECT_EQ(info.stalled, e.at("stalled").get<bool>());
    // The numbers as recorded, up to the last bits that another BLAS or CPU may change (for a solve that
    // converged: a run-away iterate's numbers prove nothing).
    if (!(info.status == SolverStatus::Solved || info.status == SolverStatus::AlmostSolved)) continue;
    const double residual = e.at("residual").get<double>();
    EXPECT_NEAR(info.residual, residual, 1e-9 * residual);
    const double objective = out.objective, recorded = e.at("objective").get<double>();
    EXPECT_NEAR(objective, recorded, 1e-9 * std::max(1.0, std::abs(recorded)));
    if (e.contains("objective_reference")) {
      const double reference = e.at("objective_reference").get<double>();
      EXPECT_NEAR(objective, reference, 1e-6 * std::max(1.0, std::abs(reference)));
    }
  }
}

// The force form's three LUs (the supernodal one, KLU, UMFPACK) take the stored Coulomb problems along the
// same path: the same status and iterations, the same answer to within the solve's residual (the 2D one ends
// on the stall rule, almost solved at 7.6e-6, where the LUs' rounding moves the best iterate).
TEST(StoredProblems, ForceFormLusAgree) {
  for (const char* name : {"biaxial_500_nu001.json", "spheres_300_coulomb_rolling.json"}) {
    SCOPED_TRACE(name);
    StoredProblem stored = readProblem(kDir + "/" + name);
    ASSERT_TRUE(stored.forceForm);
    std::vector<StoredSolve> outs;
    for (ForceFormLu lu : {ForceFormLu::Supernodal, ForceFormLu::Klu, ForceFormLu::Umfpack}) {
      stored.settings.forceFormLu = lu;
      outs.push_back(solveStored(stored));
    }
    for (const StoredSolve& out : outs) {
      EXPECT_EQ(out.info.status, outs[0].info.status);
      EXPECT_EQ(out.info.iterations, outs[0].info.iterations);
      EXPECT_LE(out.info.residual, stored.settings.acceptableTolerance);
      EXPECT_NEAR(out.objective, outs[0].objective, 10 * outs[0].info.residual * std::max(1.0, std::abs(outs[0].objective)));
      EXPECT_LT((out.lcp.y - outs[0].lcp.y).lpNorm<Eigen::Infinity>(), 10 * outs[0].info.residual);
    }
  }
}

// A step's program written and read back is the same program: the same iterates bit for bit.
TEST(StoredProblems, RoundTripIsBitIdentical) {
  const Scene free = randomPacking(200, 3, 0.5);
  Scene rolling = free;  // three force components per block: p, q and the rolling moment
  for (Disc& d : rolling.discs) d.rollingResistance = 0.1;
  for (const auto& [nu, eta] : std::vector<std::pair<double, double>>{{-1.0, 0.0}, {0.01, 0.0}, {0.0, 0.0}, {0.0, 0.1}}) {
    const Scene& scene = eta > 0 ? rolling : free;
    StepSettings s = packingStep(nu);
    if (nu == 0.0) s.tangentialCompliance = 0.05;  // with the compliance of each block
    StoredProblem original;
    original.settings = s.solver;
    const StepAssembly as = assembleProgram(scene, s, original.conic, original.lcp);
    original.forceForm = as.forceForm;
    ASSERT_EQ(as.forceForm, nu >= 0);
    int threes = 0;
    for (int b = 0; b < original.lcp.blocks(); ++b) threes += original.lcp.kinStart[b + 1] - original.lcp.kinStart[b] == 3;
    ASSERT_EQ(threes > 0, eta > 0);
    const std::string path = ::testing::TempDir() + "/gcd_roundtrip.json";
    as.forceForm ? writeProblem(path, original.lcp, s.solver) : writeProblem(path, original.conic, s.solver);
    const StoredProblem back = readProblem(path);
    std::remove(path.c_str());
    ASSERT_EQ(back.forceForm, as.forceForm);
    const StoredSolve a = solveStored(original), b = solveStored(back);
    ASSERT_EQ(a.info.status, SolverStatus::Solved) << "nu " << nu;
    EXPECT_EQ(a.info.residualHistory, b.info.residualHistory) << "nu " << nu;
    EXPECT_EQ(a.conic.y, b.conic.y) << "nu " << nu;
    EXPECT_EQ(a.conic.z, b.conic.z) << "nu " << nu;
    EXPECT_EQ(a.lcp.y, b.lcp.y) << "nu " << nu;
    EXPECT_EQ(a.lcp.sigma, b.lcp.sigma) << "nu " << nu;
    EXPECT_EQ(original.lcp.compliance, back.lcp.compliance) << "nu " << nu;
    // The dynamic step's load level (ConicProblem::loadLevel) goes with it: the replay's residuals above.
    const double level = as.forceForm ? original.lcp.loadLevel : original.conic.loadLevel;
    EXPECT_GT(level, 0.0) << "nu " << nu;
    EXPECT_EQ(level, as.forceForm ? back.lcp.loadLevel : back.conic.loadLevel) << "nu " << nu;
    if (nu == 0.0 && eta == 0.0) {
      EXPECT_GT(back.lcp.compliance.maxCoeff(), 0.0);
      // A block without "compliance" is rigid, whichever blocks around it have one.
      nlohmann::json j;
      writeProblem(path, original.lcp, s.solver);
      {
        std::ifstream in(path);
        in >> j;
      }
      j["blocks"][0].erase("compliance");
      {
        std::ofstream out(path);
        out << j.dump();
      }
      const StoredProblem mixed = readProblem(path);
      std::remove(path.c_str());
      Eigen::VectorXd expected = original.lcp.compliance;
      expected.head(original.lcp.kinStart[1]).setZero();
      EXPECT_EQ(mixed.lcp.compliance, expected);
    }
  }
}

TEST(StoredProblems, BadFilesNameTheField) {
  const std::string path = ::testing::TempDir() + "/gcd_bad.json";
  const auto expectError = [&](const std::string& text, const std::string& words) {
    {
      std::ofstream out(path);
      out << text;
    }
    try {
      readProblem(path);
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expectError("{\"n\": 1", "not valid JSON");
  expectError("{\"n\": 1, \"f\": [1], \"A\": {\"rows\": [0], \"cols\": [1], \"vals\": [1], \"m\": 1}, \"g\": [1], "
              "\"cones\": [{\"kind\": \"orthant\", \"size\": 1}]}",
              "A.cols[0] = 1 is outside [0, 0]");
  expectError("{\"n\": 1, \"f\": [1, 2], \"A\": {\"rows\": [], \"cols\": [], \"vals\": [], \"m\": 0}, \"g\": [], "
              "\"cones\": []}",
              "\"f\" has 2 entries, expected 1");
  expectError("{\"n\": 2, \"H\": {\"rows\": [1], \"cols\": [0], \"vals\": [1]}, \"f\": [0, 0], "
              "\"A\": {\"rows\": [], \"cols\": [], \"vals\": [], \"m\": 0}, \"g\": [], \"cones\": []}",
              "upper triangle");
  expectError("{\"n\": 1, \"f\": [1], \"A\": {\"rows\": [0], \"cols\": [0], \"vals\": [1], \"m\": 2}, "
              "\"g\": [1, 1], \"cones\": [{\"kind\": \"orthant\", \"size\": 1}]}",
              "the cones cover 1 rows, A has 2");
  expectError("{\"n\": 1, \"f\": [1], \"A\": {\"rows\": [0], \"cols\": [0], \"vals\": [1], \"m\": 1}, "
              "\"g\": [1], \"cones\": [{\"kind\": \"psd\", \"size\": 1}]}",
              "cones[0].kind = \"psd\"");
  expectError("{\"n\": 1, \"f\": [1], \"A\": {\"rows\": [0], \"cols\": [0], \"vals\": [1], \"m\": 1}, "
              "\"g\": [1], \"cones\": [{\"kind\": \"soc\", \"size\": 1}]}",
              "cones[0].size = 1 is outside [2, 8] for a second-order cone");
  expectError("{\"n\": 1, \"f\": [1], \"A\": {\"rows\": [0], \"cols\": [0], \"vals\": [1], \"m\": 1}, "
              "\"g\": [1], \"cones\": [{\"kind\": \"orthant\", \"size\": 1}], \"tolerance\": 2}",
              "tolerance = 2");
  std::remove(path.c_str());
}

}  // namespace
}  // namespace gcd::test
