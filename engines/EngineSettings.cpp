#include "EngineSettings.hpp"

#include "InputError.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace bp = boost::python;

namespace gcd {
namespace {

struct Attribute {
  const char* name;
  std::function<void(EngineSettings&, const bp::object&)> read;
  std::function<bp::object(const EngineSettings&)> write;
};

// An attribute that is a field of the settings, given by an accessor.
template <class T, class Field>
Attribute plain(const char* name, Field field) {
  return {name, [field](EngineSettings& e, const bp::object& v) { field(e) = bp::extract<T>(v)(); },
          [field](const EngineSettings& e) { return bp::object(field(const_cast<EngineSettings&>(e))); }};
}

// An attribute that is a string naming one value of an enum.
template <class E, class Field>
Attribute choice(const char* name, Field field, std::vector<std::pair<const char*, E>> values) {
  return {name,
          [name, field, values](EngineSettings& e, const bp::object& v) {
            const std::string s = bp::extract<std::string>(v);
            for (const auto& [text, value] : values)
              if (s == text) {
                field(e) = value;
                return;
              }
            std::string allowed;
            for (const auto& entry : values) allowed += std::string(allowed.empty() ? "'" : ", '") + entry.first + "'";
            throw InputError(std::string(name) + " = '" + s + "' is outside its allowed values (" + allowed + ")");
          },
          [field, values](const EngineSettings& e) {
            for (const auto& [text, value] : values)
              if (field(const_cast<EngineSettings&>(e)) == value) return bp::object(std::string(text));
            return bp::object();
          }};
}

const std::vector<Attribute>& table() {
  static const std::vector<Attribute> attributes = {
      {"gravity",
       [](EngineSettings& e, const bp::object& g) {
         const double gz = bp::len(g) > 2 ? double(bp::extract<double>(g[2])) : 0.0;
         e.step.gravity = Vec3(bp::extract<double>(g[0]), bp::extract<double>(g[1]), gz);
       },
       [](const EngineSettings& e) {
         return bp::object(bp::make_tuple(e.step.gravity.x(), e.step.gravity.y(), e.step.gravity.z()));
       }},
      plain<double>("theta", [](EngineSettings& e) -> double& { return e.step.theta; }),
      {"static",
       [](EngineSettings& e, const bp::object& v) {
         e.step.mode = bp::extract<bool>(v)() ? StepMode::Static : StepMode::Dynamic;
       },
       [](const EngineSettings& e) { return bp::object(e.step.mode == StepMode::Static); }},
      plain<double>("staticRegularization", [](EngineSettings& e) -> double& { return e.step.staticRegularization; }),
      plain<double>("mechanismBound", [](EngineSettings& e) -> double& { return e.step.mechanismBound; }),
      plain<double>("dilation", [](EngineSettings& e) -> double& { return e.step.dilation; }),
      plain<double>("tangentialCompliance", [](EngineSettings& e) -> double& { return e.step.tangentialCompliance; }),
      plain<double>("loadLengthFactor", [](EngineSettings& e) -> double& { return e.step.loadLengthFactor; }),
      plain<double>("rollingResistance", [](EngineSettings& e) -> double& { return e.rollingResistance; }),
      plain<int>("maxSplits", [](EngineSettings& e) -> int& { return e.step.maxSplits; }),
      plain<int>("splitAlmostSolved", [](EngineSettings& e) -> int& { return e.step.splitAlmostSolved; }),
      plain<int>("halvesAfterSplit", [](EngineSettings& e) -> int& { return e.step.halvesAfterSplit; }),
      plain<int>("releaseJams", [](EngineSettings& e) -> int& { return e.step.releaseJams; }),
      // The contact model from two switches: frictionless wins; otherwise rolling free or locked.
      {"frictionless",
       [](EngineSettings& e, const bp::object& v) {
         if (bp::extract<bool>(v)()) e.step.model = ContactModel::Frictionless;
         else if (e.step.model == ContactModel::Frictionless) e.step.model = ContactModel::Rolling;
       },
       [](const EngineSettings& e) { return bp::object(e.step.model == ContactModel::Frictionless); }},
      {"rolling",
       [](EngineSettings& e, const bp::object& v) {
         if (e.step.model != ContactModel::Frictionless)
           e.step.model = bp::extract<bool>(v)() ? ContactModel::Rolling : ContactModel::RotationsLocked;
       },
       [](const EngineSettings& e) { return bp::object(e.step.model != ContactModel::RotationsLocked); }},
      plain<double>("reachFactor", [](EngineSettings& e) -> double& { return e.step.contacts.reachFactor; }),
      plain<double>("absoluteReach", [](EngineSettings& e) -> double& { return e.step.contacts.absoluteReach; }),
      plain<double>("programReach", [](EngineSettings& e) -> double& { return e.step.contacts.programReach; }),
      plain<double>("minGap", [](EngineSettings& e) -> double& { return e.step.contacts.minGap; }),
      plain<int>("verifyRounds", [](EngineSettings& e) -> int& { return e.step.contacts.verifyRounds; }),
      plain<double>("verifyOverlap", [](EngineSettings& e) -> double& { return e.step.contacts.verifyOverlap; }),
      plain<int>("maxPairsPerGrain", [](EngineSettings& e) -> int& { return e.step.contacts.maxPairsPerGrain; }),
      choice<TriangulationKind>("triangulation",
                                [](EngineSettings& e) -> TriangulationKind& { return e.step.contacts.triangulation; },
                                {{"regular", TriangulationKind::Regular}, {"delaunay", TriangulationKind::Delaunay}}),
      choice<PairSearch>("pairSearch", [](EngineSettings& e) -> PairSearch& { return e.step.contacts.pairSearch; },
                         {{"auto", PairSearch::Auto},
                          {"triangulation", PairSearch::Triangulation},
                          {"grid", PairSearch::Grid}}),
      choice<EdgePolicy>("edges", [](EngineSettings& e) -> EdgePolicy& { return e.step.contacts.edges; },
                         {{"auto", EdgePolicy::Auto}, {"always", EdgePolicy::Always}, {"never", EdgePolicy::Never}}),
      plain<double>("tolerance", [](EngineSettings& e) -> double& { return e.step.solver.tolerance; }),
      plain<double>("acceptableTolerance",
                    [](EngineSettings& e) -> double& { return e.step.solver.acceptableTolerance; }),
      plain<int>("maxIterations", [](EngineSettings& e) -> int& { return e.step.solver.maxIterations; }),
      plain<int>("stallIterations", [](EngineSettings& e) -> int& { return e.step.solver.stallIterations; }),
      plain<double>("stepFraction", [](EngineSettings& e) -> double& { return e.step.solver.stepFraction; }),
      plain<int>("centralityCorrectors",
                 [](EngineSettings& e) -> int& { return e.step.solver.centralityCorrectors; }),
      plain<int>("threads", [](EngineSettings& e) -> int& { return e.step.solver.threads; }),
      plain<bool>("reuseOrdering", [](EngineSettings& e) -> bool& { return e.step.solver.reuseOrdering; }),
      plain<std::string>("exportProblem", [](EngineSettings& e) -> std::string& { return e.exportProblem; }),
  };
  return attributes;
}

}  // namespace

EngineSettings readEngineSettings(const bp::dict& d) {
  EngineSettings e;
  e.step.dt = 1.0;  // replaced by O.dt at every step
  for (const Attribute& a : table())
    if (d.has_key(a.name)) a.read(e, d[a.name]);
  if (e.rollingResistance > kMaxRollingResistance || std::isnan(e.rollingResistance))
    throw InputError("rollingResistance = " + std::to_string(e.rollingResistance) +
                     " is outside its allowed range [0, 100] (or negative: from each body's material)");
  if (!d.has_key("acceptableTolerance"))
    e.step.solver.acceptableTolerance = std::max(e.step.solver.acceptableTolerance, e.step.solver.tolerance);
  return e;
}

bp::dict defaultEngineSettings() {
  const EngineSettings e;
  bp::dict d;
  for (const Attribute& a : table()) d[a.name] = a.write(e);
  return d;
}

}  // namespace gcd
