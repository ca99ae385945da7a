# gcd_core: the pure C++ core (no YADE, no Python).
add_library(gcd_core STATIC
  ContactDynamics.cpp
  SphereDynamics.cpp
  StepDriver.cpp
  assembly/SphereAssembler.cpp
  assembly/StepAssembler.cpp
  contact/PotentialContacts.cpp
  contact/SphereContacts.cpp
  scene/Validation.cpp
  solver/BlockProducts.cpp
  solver/CholmodSolver.cpp
  solver/CompositeCone.cpp
  solver/ConicKkt.cpp
  solver/ConicProblem.cpp
  solver/DenseSolver.cpp
  solver/InteriorPointSolver.cpp
  solver/KktSystem.cpp
  solver/JamRelease.cpp
  solver/KluSolver.cpp
  solver/LcpKkt.cpp
  solver/LcpProblem.cpp
  solver/LinearSolver.cpp
  solver/Orthant.cpp
  solver/ProblemIO.cpp
  solver/ReducedMatrix.cpp
  solver/SecondOrderCone.cpp
  solver/SolverSettings.cpp
  solver/Multifrontal.cpp
  solver/UmfpackSolver.cpp
  util/Packing.cpp
  util/TwoThreads.cpp
  util/SpherePacking.cpp
)
target_include_directories(gcd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gcd_core PUBLIC Eigen3::Eigen PRIVATE CGAL::CGAL gcd_cholmod nlohmann_json::nlohmann_json)
