// Boost.Python module gcd._gcd: the YADE stepper and a few core utilities for scripts and tests.
#include "EngineSettings.hpp"
#include "InputError.hpp"
#include "YadeStepper.hpp"
#include "util/Packing.hpp"
#include "util/SpherePacking.hpp"

#include <boost/python.hpp>

namespace bp = boost::python;

namespace {

void translateInputError(const gcd::InputError& e) { PyErr_SetString(PyExc_ValueError, e.what()); }

// Deposited discs for scripts: a list of (x, y, radius), see util/Packing.hpp.
bp::list deposit(int count, double rMin, double rMax, double width, unsigned long seed) {
  gcd::DepositionSpec spec;
  spec.count = count;
  spec.rMin = rMin;
  spec.rMax = rMax;
  spec.width = width;
  spec.seed = seed;
  if (!(count >= 0 && rMin > 0 && rMax >= rMin && width > 2 * rMax))
    throw gcd::InputError("deposit: need count >= 0, 0 < rMin <= rMax and width > 2 rMax");
  bp::list out;
  for (const gcd::Disc& d : gcd::depositDiscs(spec)) out.append(bp::make_tuple(d.pos.x(), d.pos.y(), d.radius));
  return out;
}

// Deposited spheres for scripts: a list of (x, y, z, radius), see util/SpherePacking.hpp.
bp::list depositSpheres(int count, double rMin, double rMax, double width, double depth, unsigned long seed) {
  gcd::SphereDepositionSpec spec;
  spec.count = count;
  spec.rMin = rMin;
  spec.rMax = rMax;
  spec.width = width;
  spec.depth = depth;
  spec.seed = seed;
  bp::list out;
  for (const gcd::Sphere& s : gcd::depositSpheres(spec))
    out.append(bp::make_tuple(s.pos.x(), s.pos.y(), s.pos.z(), s.radius));
  return out;
}

}  // namespace

BOOST_PYTHON_MODULE(_gcd) {
  bp::register_exception_translator<gcd::InputError>(&translateInputError);
  bp::class_<gcd::YadeStepper, boost::noncopyable>("YadeStepper", bp::init<bp::dict>())
      .def("step", &gcd::YadeStepper::step)
      .def("info", &gcd::YadeStepper::info)
      .def("contacts", &gcd::YadeStepper::contacts)
      .def("mirror", &gcd::YadeStepper::mirror)
      .def("tangentialForces", &gcd::YadeStepper::tangentialForces)
      .def("setTangentialForces", &gcd::YadeStepper::setTangentialForces);
  bp::def("defaults", &gcd::defaultEngineSettings,
          "The engine attributes and their defaults, read from the core's settings structs (gcd.SETTINGS).");
  bp::def("deposit", &deposit, (bp::arg("count"), bp::arg("rMin"), bp::arg("rMax"), bp::arg("width"),
                                bp::arg("seed") = 1),
          "Discs deposited one by one under gravity -y in [0, width] above y = 0 (Visscher-Bolsterli): a list of "
          "(x, y, radius). Deterministic.");
  bp::def("depositSpheres", &depositSpheres,
          (bp::arg("count"), bp::arg("rMin"), bp::arg("rMax"), bp::arg("width"), bp::arg("depth"), bp::arg("seed") = 1),
          "Spheres deposited one by one under gravity -z in the box [0, width] x [0, depth] above z = 0 (sequential "
          "deposition, each on three supports or the floor): a list of (x, y, z, radius). Deterministic.");
}
