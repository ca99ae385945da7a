find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(gcd_core_tests
  pkg/ContactDynamicsTest.cpp
  pkg/PhysicsTest.cpp
  pkg/contact/PotentialContactsTest.cpp
  pkg/scene/ValidationTest.cpp
  pkg/solver/InteriorPointSolverTest.cpp
  pkg/util/PackingTest.cpp
)
target_include_directories(gcd_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/pkg)
target_link_libraries(gcd_core_tests PRIVATE gcd_core GTest::gtest_main)
gtest_discover_tests(gcd_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
