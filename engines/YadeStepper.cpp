#include "YadeStepper.hpp"

#include "EngineSettings.hpp"
#include "InputError.hpp"
#include "scene/Validation.hpp"
#include "util/Clock.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>

namespace bp = boost::python;

namespace gcd {
namespace {

using Vector3 = Eigen::Matrix<double, 3, 1>;
using Quaternion = Eigen::Quaternion<double>;
[[noreturn]] void bodyError(int id, const std::string& what) {
  std::ostringstream os;
  os << "body " << id << ": " << what;
  throw InputError(os.str());
}

// Attributes read and written at every step through names made once: boost.python's obj.attr("name") builds
// the name's Python string at every call (PyObject_GetAttrString), a dozen times per body and step.
struct Names {
  PyObject *id, *isStandalone, *shape, *state, *blockedDOFs, *pos, *ori, *vel, *angVel, *inertia, *radius, *mass,
      *mat, *phys, *normalForce, *shearForce;
};
const Names& names() {
  // Interned strings kept for the process (plain pointers: no destructor after the interpreter has gone).
  static const Names n{PyUnicode_InternFromString("id"),      PyUnicode_InternFromString("isStandalone"),
                       PyUnicode_InternFromString("shape"),   PyUnicode_InternFromString("state"),
                       PyUnicode_InternFromString("blockedDOFs"), PyUnicode_InternFromString("pos"),
                       PyUnicode_InternFromString("ori"),     PyUnicode_InternFromString("vel"),
                       PyUnicode_InternFromString("angVel"),  PyUnicode_InternFromString("inertia"),
                       PyUnicode_InternFromString("radius"),  PyUnicode_InternFromString("mass"),
                       PyUnicode_InternFromString("mat"),     PyUnicode_InternFromString("phys"),
                       PyUnicode_InternFromString("normalForce"), PyUnicode_InternFromString("shearForce")};
  return n;
}
bp::object getAttr(const bp::object& o, PyObject* name) {
  PyObject* value = PyObject_GetAttr(o.ptr(), name);
  if (value == nullptr) bp::throw_error_already_set();
  return bp::object(bp::handle<>(value));
}
void setAttr(const bp::object& o, PyObject* name, const bp::object& value) {
  if (PyObject_SetAttr(o.ptr(), name, value.ptr()) < 0) bp::throw_error_already_set();
}

std::string blockedOf(const bp::object& state) { return bp::extract<std::string>(getAttr(state, names().blockedDOFs)); }

bool holds(const std::string& blocked, const char* letters) {
  for (const char* c = letters; *c; ++c)
    if (blocked.find(*c) == std::string::npos) return false;
  return true;
}

std::string className(const bp::object& o) {
  return bp::extract<std::string>(o.attr("__class__").attr("__name__"));
}

double frictionAngle(const bp::object& body, int id) {
  bp::object mat = body.attr("mat");
  if (!PyObject_HasAttrString(mat.ptr(), "frictionAngle"))
    bodyError(id, "material " + className(mat) + " has no frictionAngle (use FrictMat or a subclass)");
  return bp::extract<double>(mat.attr("frictionAngle"));
}

// Rolling resistance from YADE's material, by the rules of its Ip2_CohFrictMat_CohFrictMat_CohFrictPhys: a
// body has a rolling moment only with a CohFrictMat whose momentRotationLaw is on and alphaKr > 0 (else 0:
// its contacts roll freely, as YADE gives a moment only when both materials have one); etaRoll < 0, an
// elastic moment without limit, reads as relative rolling locked (kMaxRollingResistance); the pair's limit
// is then rollingLimit (StepAssembler.hpp). `override` >= 0 replaces every body's value, walls included.
double rollingResistance(const bp::object& body, int id, double override) {
  if (override >= 0) return override;
  const bp::object mat = body.attr("mat");
  for (const char* a : {"etaRoll", "momentRotationLaw", "alphaKr"})
    if (!PyObject_HasAttrString(mat.ptr(), a)) return 0.0;
  if (!bp::extract<bool>(mat.attr("momentRotationLaw"))() || !(bp::extract<double>(mat.attr("alphaKr"))() > 0))
    return 0.0;
  const double eta = bp::extract<double>(mat.attr("etaRoll"));
  if (eta < 0) return kMaxRollingResistance;
  if (!(eta <= kMaxRollingResistance))
    bodyError(id, "material " + className(mat) + " has etaRoll = " + std::to_string(eta) +
                      ", outside the allowed range [0, 100] (or negative: relative rolling locked)");
  return eta;
}

}  // namespace

YadeStepper::YadeStepper(const bp::dict& d) {
  const EngineSettings e = readEngineSettings(d);
  settings_ = e.step;
  rollingOverride_ = e.rollingResistance;
  exportDirectory_ = e.exportProblem;
  validateSettings(settings_);
}

// One Sphere body as read in the single pass over O.bodies, before the scene's dimension is known.
struct GrainRecord {
  int id;
  bp::object state;
  std::string blocked;
  Vector3 pos, vel, angVel, inertia, force, torque;
  Quaternion ori;
  double radius, mass, friction, rolling;
};

// A Wall body before its sense is resolved (sense 0: the side the grains are on).
struct PendingWall {
  int id;
  int axis;
  int sense;
  bp::object state;
  Vector3 pos;
  Vector3 vel;
  double friction;
  bool forceControlled;
  double force;  // along +axis
  double mass;
  double rollingResistance;
};

namespace {

// Friction angle and rolling resistance of each material, read once per material and pass: bodies share
// materials. A material of O.materials is known by its id (after O.load every access to b.mat makes a new
// Python object); one outside O.materials (id < 0) by its object, which the cache holds so that its address
// stays its own while the cache lives.
class MaterialCache {
 public:
  explicit MaterialCache(double rollingOverride) : override_(rollingOverride) {}
  std::pair<double, double> of(const bp::object& body, int id) {
    bp::object mat = getAttr(body, names().mat);
    const int matId = bp::extract<int>(getAttr(mat, names().id));
    if (matId >= 0) {
      if (static_cast<size_t>(matId) >= byId_.size()) byId_.resize(static_cast<size_t>(matId) + 1);
      if (!byId_[matId].first) byId_[matId] = {true, read(body, id)};
      return byId_[matId].second;
    }
    const auto it = byObject_.find(mat.ptr());
    if (it != byObject_.end()) return it->second.second;
    const std::pair<double, double> values = read(body, id);
    byObject_.emplace(mat.ptr(), std::make_pair(mat, values));
    return values;
  }

 private:
  std::pair<double, double> read(const bp::object& body, int id) const {
    return {frictionAngle(body, id), rollingResistance(body, id, override_)};
  }
  double override_;
  std::vector<std::pair<bool, std::pair<double, double>>> byId_;
  std::unordered_map<PyObject*, std::pair<bp::object, std::pair<double, double>>> byObject_;
};

PendingWall readWall(const bp::object& b, const bp::object& state, const bp::object& forceOf, int id,
                     MaterialCache& materials) {
  const bp::object shape = b.attr("shape");
  const int axis = bp::extract<int>(shape.attr("axis"));
  // A wall free along its own axis (blockedDOFs without that letter) is a force-controlled platen, loaded by
  // its O.forces force along the axis; otherwise it moves with its velocity.
  const bool free = blockedOf(state).find("xyz"[axis]) == std::string::npos;
  const Vector3 f = bp::extract<Vector3>(forceOf(id));
  const auto [friction, rolling] = materials.of(b, id);
  return {id, axis, bp::extract<int>(shape.attr("sense")), state, bp::extract<Vector3>(state.attr("pos")),
          bp::extract<Vector3>(state.attr("vel")), friction, free, f[axis], bp::extract<double>(state.attr("mass")),
          rolling};
}

// The wall's sense: its own, or for sense 0 the side the grains (positions along its axis) are on.
int wallSense(const PendingWall& pw, const std::vector<double>& along, const char* grains) {
  if (pw.sense != 0) return pw.sense;
  int above = 0, below = 0;
  for (double x : along) (x >= pw.pos[pw.axis] ? above : below)++;
  if (above > 0 && below > 0)
    bodyError(pw.id, std::string("a Wall with sense 0 and ") + grains + " on both sides: give it sense +1 or -1");
  return below > 0 ? -1 : 1;
}

PyObject* shapeClass(const char* name) {
  const bp::object cls = bp::import("yade.wrapper").attr(name);
  Py_INCREF(cls.ptr());  // kept for the process
  return cls.ptr();
}

// One pass over the bodies: the Sphere bodies into `grains`, the walls returned; anything else is an error
// naming the body. Shapes are told apart by their Python type (a pointer comparison), forces read through
// O.forces' bound methods, materials once each.
std::vector<PendingWall> readBodies(const bp::object& O, double rollingOverride, std::vector<GrainRecord>& grains) {
  if (bp::extract<bool>(O.attr("periodic")))
    throw InputError("the scene is periodic (O.periodic = True): periodic cells are not supported yet");
  // The classes live as long as the yade.wrapper module, i.e. the process: plain pointers, no reference
  // held by a static object (whose destructor would run after the interpreter has gone).
  static PyObject* const sphereType = shapeClass("Sphere");
  static PyObject* const wallType = shapeClass("Wall");
  const bp::object bodies = O.attr("bodies");
  const bp::object forces = O.attr("forces");
  const bp::object forceOf = forces.attr("f"), torqueOf = forces.attr("t");
  MaterialCache materials(rollingOverride);
  const long nb = bp::len(bodies);
  grains.clear();
  grains.reserve(static_cast<size_t>(nb));
  std::vector<PendingWall> walls;
  const Names& n = names();
  for (long k = 0; k < nb; ++k) {
    const bp::object b = bodies[k];
    if (b.is_none()) continue;
    const int id = bp::extract<int>(getAttr(b, n.id));
    if (!bp::extract<bool>(getAttr(b, n.isStandalone)))  // a clump or a clump member
      bodyError(id, "clumps are not supported yet");
    const bp::object shape = getAttr(b, n.shape);
    const PyObject* type = reinterpret_cast<PyObject*>(Py_TYPE(shape.ptr()));
    const bp::object state = getAttr(b, n.state);
    if (type == wallType) {
      walls.push_back(readWall(b, state, forceOf, id, materials));
      continue;
    }
    if (type != sphereType)
      bodyError(id, "shape " + className(shape) + " is not supported (gcd handles Sphere and Wall)");
    GrainRecord g;
    g.id = id;
    g.state = state;
    g.blocked = blockedOf(state);
    g.pos = bp::extract<Vector3>(getAttr(state, n.pos));
    g.ori = bp::extract<Quaternion>(getAttr(state, n.ori));
    g.vel = bp::extract<Vector3>(getAttr(state, n.vel));
    g.angVel = bp::extract<Vector3>(getAttr(state, n.angVel));
    g.inertia = bp::extract<Vector3>(getAttr(state, n.inertia));
    g.force = bp::extract<Vector3>(forceOf(id));
    g.torque = bp::extract<Vector3>(torqueOf(id));
    g.radius = bp::extract<double>(getAttr(shape, n.radius));
    g.mass = bp::extract<double>(getAttr(state, n.mass));
    std::tie(g.friction, g.rolling) = materials.of(b, id);
    grains.push_back(std::move(g));
  }
  return walls;
}

}  // namespace

int YadeStepper::sceneDimension(const std::vector<GrainRecord>& grains) const {
  int disc = -1, sphere = -1;
  std::string discBlocked, sphereBlocked;
  bool flat = true;
  for (const GrainRecord& g : grains) {
    if (holds(g.blocked, "xyzXYZ")) {  // kinematic: neither 2D nor 3D
      flat = flat && g.pos.z() == 0.0;
      continue;
    }
    if (holds(g.blocked, "zXY")) {
      if (disc < 0) {
        disc = g.id;
        discBlocked = g.blocked;
      }
    } else if (sphere < 0) {
      sphere = g.id;
      sphereBlocked = g.blocked;
    }
    if (disc >= 0 && sphere >= 0)
      bodyError(sphere, "a Sphere free to move out of the xy plane (blockedDOFs='" + sphereBlocked +
                            "') in a scene where body " + std::to_string(disc) + " is a 2D disc (blockedDOFs='" +
                            discBlocked + "'): block 'zXY' on every moving sphere for a 2D scene, or on none "
                            "for a 3D one");
  }
  if (disc >= 0) {
    if (settings_.gravity.z() != 0.0)
      bodyError(disc, "a 2D disc (blockedDOFs='" + discBlocked + "') with gravity[2] = " +
                          std::to_string(settings_.gravity.z()) +
                          ": a 2D scene needs gravity in the xy plane (or free z, X, Y for 3D spheres)");
    return 2;
  }
  if (sphere >= 0) return 3;
  return flat && settings_.gravity.z() == 0.0 ? 2 : 3;
}

namespace {

// The walls' senses (checked before anything is replaced: a scene that throws leaves the last step's state).
std::vector<int> wallSenses(const std::vector<GrainRecord>& grains, const std::vector<PendingWall>& walls,
                            const char* what) {
  std::vector<int> senses;
  std::vector<double> along;
  for (const PendingWall& pw : walls) {
    along.clear();
    for (const GrainRecord& g : grains) along.push_back(g.pos[pw.axis]);
    senses.push_back(wallSense(pw, along, what));
  }
  return senses;
}

}  // namespace

void YadeStepper::readDiscs(const std::vector<GrainRecord>& grains, const std::vector<PendingWall>& walls) {
  for (const PendingWall& pw : walls)
    if (pw.axis == 2) bodyError(pw.id, "a Wall with axis 2 (normal z) has no meaning for discs in the xy plane");
  const std::vector<int> senses = wallSenses(grains, walls, "discs");
  scene_.discs.clear();
  scene_.walls.clear();
  grainBodies_.clear();
  wallBodies_.clear();
  for (const GrainRecord& g : grains) {
    const auto has = [&](char c) { return g.blocked.find(c) != std::string::npos; };
    Disc d;
    d.id = g.id;
    d.pos = Vec2(g.pos.x(), g.pos.y());
    d.vel = Vec2(g.vel.x(), g.vel.y());
    d.angVel = g.angVel.z();
    d.radius = g.radius;
    d.mass = g.mass;
    d.inertia = g.inertia.z();
    d.force = Vec2(g.force.x(), g.force.y());
    d.torque = g.torque.z();
    d.frictionAngle = g.friction;
    d.rollingResistance = g.rolling;
    d.blocked = static_cast<std::uint8_t>((has('x') ? kDofX : 0) | (has('y') ? kDofY : 0) | (has('Z') ? kDofRot : 0));
    if (d.blocked == kDofAll && !(d.mass > 0)) {  // a kinematic body: its mass never enters the step
      d.mass = 1.0;
      d.inertia = 1.0;
    }
    scene_.discs.push_back(d);
    grainBodies_.push_back({g.id, g.state, g.pos.z(), g.vel.z(), g.angVel, g.ori});
  }
  for (size_t k = 0; k < walls.size(); ++k) {
    const PendingWall& pw = walls[k];
    const int sense = senses[k];
    Wall w;
    w.id = pw.id;
    w.point = Vec2(pw.pos.x(), pw.pos.y());
    w.normal = Vec2::Zero();
    w.normal[pw.axis] = sense;
    w.vel = Vec2(pw.vel.x(), pw.vel.y());
    w.frictionAngle = pw.friction;
    w.rollingResistance = pw.rollingResistance;
    w.forceControlled = pw.forceControlled;
    w.force = pw.force * sense;  // along the inward normal
    w.mass = pw.forceControlled ? std::max(pw.mass, 0.0) : 0.0;
    scene_.walls.push_back(w);
    wallBodies_.push_back({pw.id, pw.state, pw.pos.z(), pw.vel.z(), Vector3::Zero(), Quaternion::Identity()});
  }
}

void YadeStepper::readSpheres(const std::vector<GrainRecord>& grains, const std::vector<PendingWall>& walls) {
  for (const GrainRecord& g : grains) {
    const Vector3& inertia = g.inertia;
    if (!holds(g.blocked, "xyzXYZ") && !(std::abs(inertia.x() - inertia.y()) <= 1e-9 * std::abs(inertia.x()) &&
                                         std::abs(inertia.x() - inertia.z()) <= 1e-9 * std::abs(inertia.x())))
      bodyError(g.id, "state.inertia = (" + std::to_string(inertia.x()) + ", " + std::to_string(inertia.y()) + ", " +
                          std::to_string(inertia.z()) +
                          ") is not isotropic: gcd's spheres need three equal principal inertias");
  }
  const std::vector<int> senses = wallSenses(grains, walls, "spheres");
  sphereScene_.spheres.clear();
  sphereScene_.walls.clear();
  grainBodies_.clear();
  wallBodies_.clear();
  for (const GrainRecord& g : grains) {
    Sphere sp;
    sp.id = g.id;
    sp.pos = g.pos;
    sp.ori = g.ori;
    sp.vel = g.vel;
    sp.angVel = g.angVel;
    sp.radius = g.radius;
    sp.mass = g.mass;
    sp.force = g.force;
    sp.torque = g.torque;
    sp.frictionAngle = g.friction;
    sp.rollingResistance = g.rolling;
    for (int k = 0; k < 6; ++k)
      if (g.blocked.find("xyzXYZ"[k]) != std::string::npos) sp.blocked |= static_cast<std::uint8_t>(1 << k);
    const Vector3& inertia = g.inertia;
    if (sp.blocked == kSphereDofAll) {  // a kinematic body: its mass and inertia never enter
      if (!(sp.mass > 0)) sp.mass = 1.0;
      sp.inertia = inertia.x() > 0 ? inertia.x() : 1.0;
    } else {
      sp.inertia = inertia.x();  // isotropic (checked above)
    }
    sphereScene_.spheres.push_back(sp);
    grainBodies_.push_back({g.id, g.state, g.pos.z(), g.vel.z(), g.angVel, g.ori});
  }
  for (size_t k = 0; k < walls.size(); ++k) {
    const PendingWall& pw = walls[k];
    const int sense = senses[k];
    Plane w;
    w.id = pw.id;
    w.point = pw.pos;
    w.normal = Vec3::Zero();
    w.normal[pw.axis] = sense;
    w.vel = pw.vel;
    w.frictionAngle = pw.friction;
    w.rollingResistance = pw.rollingResistance;
    w.forceControlled = pw.forceControlled;
    w.force = pw.force * sense;
    w.mass = pw.forceControlled ? std::max(pw.mass, 0.0) : 0.0;
    sphereScene_.walls.push_back(w);
    wallBodies_.push_back({pw.id, pw.state, pw.pos.z(), pw.vel.z(), Vector3::Zero(), Quaternion::Identity()});
  }
}

void YadeStepper::writeDiscs(double dt) {
  for (size_t i = 0; i < scene_.discs.size(); ++i) {
    const DiscState& o = last_.discs[i];
    const BodyRef& ref = grainBodies_[i];
    const double dphi = o.angle - scene_.discs[i].angle;
    setAttr(ref.state, names().pos, bp::object(Vector3(o.pos.x(), o.pos.y(), ref.z)));
    setAttr(ref.state, names().vel, bp::object(Vector3(o.vel.x(), o.vel.y(), ref.velZ)));
    setAttr(ref.state, names().angVel, bp::object(Vector3(ref.angVel.x(), ref.angVel.y(), o.angVel)));
    setAttr(ref.state, names().ori,
            bp::object(Quaternion(Eigen::AngleAxisd(dphi, Vector3::UnitZ()) * ref.ori).normalized()));
  }
  for (size_t w = 0; w < wallBodies_.size(); ++w) {
    const BodyRef& ref = wallBodies_[w];
    const Vec2& p = last_.wallPoints[w];
    const Vec2& v = last_.wallVelocities[w];
    setAttr(ref.state, names().pos, bp::object(Vector3(p.x(), p.y(), ref.z + dt * ref.velZ)));
    if (scene_.walls[w].forceControlled) setAttr(ref.state, names().vel, bp::object(Vector3(v.x(), v.y(), ref.velZ)));
  }
}

void YadeStepper::writeSpheres() {
  for (size_t i = 0; i < sphereScene_.spheres.size(); ++i) {
    const SphereState& o = last3_.spheres[i];
    const bp::object& st = grainBodies_[i].state;
    setAttr(st, names().pos, bp::object(Vector3(o.pos)));
    setAttr(st, names().vel, bp::object(Vector3(o.vel)));
    setAttr(st, names().angVel, bp::object(Vector3(o.angVel)));
    setAttr(st, names().ori, bp::object(Quaternion(o.ori)));
  }
  for (size_t w = 0; w < wallBodies_.size(); ++w) {
    const bp::object& st = wallBodies_[w].state;
    setAttr(st, names().pos, bp::object(Vector3(last3_.wallPoints[w])));
    if (sphereScene_.walls[w].forceControlled) setAttr(st, names().vel, bp::object(Vector3(last3_.wallVelocities[w])));
  }
}

bool YadeStepper::step(const bp::object& O) {
  const auto t0 = Clock::now();
  const double dt = bp::extract<double>(O.attr("dt"));
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("O.dt = " + std::to_string(dt) + " is outside (0, inf)");
  std::vector<GrainRecord> grains;
  const std::vector<PendingWall> walls = readBodies(O, rollingOverride_, grains);
  const int dimension = sceneDimension(grains);
  dimension == 2 ? readDiscs(grains, walls) : readSpheres(grains, walls);
  settings_.dt = dt;
  const std::string stem = "step-" + std::to_string(bp::extract<long>(O.attr("iter"))());
  if (dimension == 2) {
    if (!discs_) discs_ = std::make_unique<ContactDynamics>(settings_);
    else if (discs_->settings().dt != dt) discs_->setSettings(settings_);
    if (!exportDirectory_.empty()) discs_->setExport(exportDirectory_, stem);
  } else {
    if (!spheres_) spheres_ = std::make_unique<SphereDynamics>(settings_);
    else if (spheres_->settings().dt != dt) spheres_->setSettings(settings_);
    if (!exportDirectory_.empty()) spheres_->setExport(exportDirectory_, stem);
  }
  readSeconds_ = secondsSince(t0);
  if (dimension == 2)
    last_ = discs_->step(scene_);
  else
    last3_ = spheres_->step(sphereScene_);
  // Only now: a step that throws (bad input) leaves info() and contacts() on the last step that ran.
  dimension_ = dimension;
  hasResult_ = true;
  if (!(dimension == 2 ? last_.solved() : last3_.solved())) return false;
  // Kept across steps (readDiscs / readSpheres leave them).
  dimension == 2 ? rememberTangentialForces(last_, scene_) : rememberTangentialForces(last3_, sphereScene_);
  const auto tw = Clock::now();
  dimension == 2 ? writeDiscs(dt) : writeSpheres();
  writeSeconds_ = secondsSince(tw);
  return true;
}

namespace {

bp::list toList(const std::vector<double>& values) {
  bp::list out;
  for (double v : values) out.append(v);
  return out;
}

bp::tuple tuple(const Vec2& v) { return bp::make_tuple(v.x(), v.y()); }
bp::tuple tuple(const Vec3& v) { return bp::make_tuple(v.x(), v.y(), v.z()); }

// The diagnostics both results have.
template <class Result>
void common(const Result& r, bp::dict& d) {
  const SolveInfo& s = r.solve;
  d["status"] = std::string(toString(s.status));
  d["solved"] = r.solved();
  d["iterations"] = s.iterations;
  d["residual"] = s.residual;
  d["stalled"] = s.stalled;
  d["primalResidual"] = s.primalResidual;
  d["dualResidual"] = s.dualResidual;
  d["complementarity"] = s.complementarity;
  d["residualHistory"] = toList(s.residualHistory);
  d["stepLengths"] = toList(s.stepLengths);
  d["factorizations"] = s.factorizations;
  d["factorizationSeconds"] = s.factorizationSeconds;
  d["solveSeconds"] = s.solveSeconds;
  d["solves"] = s.solves;
  d["substitutionSeconds"] = s.substitutionSeconds;
  d["analyseSeconds"] = s.analyseSeconds;
  d["symbolicReused"] = s.symbolicReused;
  d["orderingKept"] = s.orderingKept;
  d["factorNnz"] = s.factorNnz;
  d["potentialContacts"] = r.potentialContacts;
  d["activeContacts"] = r.activeContacts;
  d["contactSeconds"] = r.contactSeconds;
  d["assemblySeconds"] = r.assemblySeconds;
  d["stepSeconds"] = r.stepSeconds;
  d["maxOverlap"] = r.maxOverlap;
  d["flowRuleResidual"] = r.flowRuleResidual;
  d["penetration"] = r.penetration;
  d["coneResidual"] = r.coneResidual;
  d["forceResolution"] = r.forceResolution;
  d["addedContacts"] = r.addedContacts;
  d["reserveContacts"] = r.reserveContacts;
  d["reserveAdded"] = r.reserveAdded;
  d["softenedContacts"] = r.solve.softenedContacts;
  d["substeps"] = r.substeps;
  d["splitFrom"] = std::string(toString(r.splitFrom));
}

template <class Result, class Walls>
bp::dict wallForces(const Result& r, const Walls& walls) {
  bp::dict out;
  for (size_t w = 0; w < walls.size() && w < r.wallForces.size(); ++w) out[walls[w].id] = tuple(r.wallForces[w]);
  return out;
}

// One contact as a dict (2D: normal a 2-tuple, q and slip scalars; 3D: 3-tuples).
template <class Contact>
bp::dict contactDict(const Contact& c) {
  bp::dict d;
  d["ids"] = bp::make_tuple(c.a, c.b);
  d["wall"] = c.wall;
  d["normal"] = tuple(c.normal);
  d["gap"] = c.gap;
  d["mu"] = c.mu;
  d["p"] = c.p;
  d["closing"] = c.closing;
  d["state"] = std::string(toString(c.state));
  return d;
}

}  // namespace

bp::dict YadeStepper::info() const {
  bp::dict d;
  if (!hasResult_) return d;
  d["dimension"] = dimension_;
  d["readSeconds"] = readSeconds_;
  d["writeSeconds"] = writeSeconds_;
  d["mirrorSeconds"] = mirrorSeconds_;
  d["walls"] = static_cast<int>(wallBodies_.size());
  if (dimension_ == 2) {
    common(last_, d);
    d["looseDiscs"] = d["looseGrains"] = last_.looseDiscs;
    d["discs"] = static_cast<int>(scene_.discs.size());
    d["wallForces"] = wallForces(last_, scene_.walls);
  } else {
    common(last3_, d);
    d["looseSpheres"] = d["looseGrains"] = last3_.looseSpheres;
    d["spheres"] = static_cast<int>(sphereScene_.spheres.size());
    d["wallForces"] = wallForces(last3_, sphereScene_.walls);
  }
  return d;
}

bp::list YadeStepper::tangentialForces() const {
  bp::list out;
  for (const auto& [key, q] : scene_.tangentialForces) out.append(bp::make_tuple(key[0], key[1], key[2] != 0, q));
  for (const auto& [key, q] : sphereScene_.tangentialForces)
    out.append(bp::make_tuple(key[0], key[1], key[2] != 0, bp::make_tuple(q.x(), q.y(), q.z())));
  return out;
}

void YadeStepper::setTangentialForces(const bp::list& forces) {
  scene_.tangentialForces.clear();
  sphereScene_.tangentialForces.clear();
  for (long i = 0; i < bp::len(forces); ++i) {
    const bp::object e = forces[i];
    const int a = bp::extract<int>(e[0]), b = bp::extract<int>(e[1]);
    const bool wall = bp::extract<bool>(e[2]);
    const bp::extract<double> scalar(e[3]);
    if (scalar.check()) {
      scene_.tangentialForces[pairKey(a, b, wall)] = scalar();
    } else {
      const bp::object q = e[3];
      sphereScene_.tangentialForces[pairKey(a, b, wall)] =
          Vec3(bp::extract<double>(q[0]), bp::extract<double>(q[1]), bp::extract<double>(q[2]));
    }
  }
}

bp::list YadeStepper::contacts() const {
  bp::list out;
  if (!hasResult_) return out;
  if (dimension_ == 2) {
    for (const ContactResult& c : last_.contacts) {
      bp::dict d = contactDict(c);
      d["q"] = c.q;
      d["slip"] = c.slip;
      d["elasticSlip"] = c.elasticSlip;
      d["m"] = c.m;
      d["rolling"] = c.rolling;
      d["rollingLimit"] = c.rollingLimit;
      out.append(d);
    }
  } else {
    for (const SphereContactResult& c : last3_.contacts) {
      bp::dict d = contactDict(c);
      d["q"] = tuple(c.q);
      d["slip"] = tuple(c.slip);
      d["elasticSlip"] = tuple(c.elasticSlip);
      d["m"] = tuple(c.m);
      d["rolling"] = tuple(c.rolling);
      d["rollingLimit"] = c.rollingLimit;
      out.append(d);
    }
  }
  return out;
}

// The active contacts of the last step as YADE interactions with their forces (mirrorInteractions):
// normalForce and shearForce are the force on the second body (YADE's convention), id1 the first grain or,
// for a wall contact, the wall (the force on the grain is then p n - q).
void YadeStepper::mirror(const bp::object& O) {
  if (!hasResult_) return;
  const auto t0 = Clock::now();
  O.attr("interactions").attr("clear")();
  const bp::object create = bp::import("yade.utils").attr("createInteraction");
  const Names& n = names();
  const auto put = [&](const auto& c, const Vector3& normal, const Vector3& q) {
    if (c.state == ContactState::Open) return;
    const bp::object i = c.wall ? create(c.b, c.a) : create(c.a, c.b);
    const bp::object phys = getAttr(i, n.phys);
    setAttr(phys, n.normalForce, bp::object(Vector3(c.p * normal)));
    setAttr(phys, n.shearForce, bp::object(Vector3((c.wall ? -1.0 : 1.0) * q)));
  };
  if (dimension_ == 2) {
    for (const ContactResult& c : last_.contacts) {
      const Vector3 n(c.normal.x(), c.normal.y(), 0.0);
      put(c, n, Vector3(-c.q * n.y(), c.q * n.x(), 0.0));
    }
  } else {
    for (const SphereContactResult& c : last3_.contacts) put(c, Vector3(c.normal), Vector3(c.q));
  }
  mirrorSeconds_ = secondsSince(t0);
}

}  // namespace gcd
