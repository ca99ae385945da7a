find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(gcd_core_tests
  pkg/ContactDynamicsTest.cpp
  pkg/PhysicsTest.cpp
  pkg/SpherePhysicsTest.cpp
  pkg/NonAssociatedTest.cpp
  pkg/SphereNonAssociatedTest.cpp
  pkg/SphereRollingTest.cpp
  pkg/RollingResistanceTest.cpp
  pkg/StaticTest.cpp
  pkg/contact/PotentialContactsTest.cpp
  pkg/contact/SphereContactsTest.cpp
  pkg/scene/ValidationTest.cpp
  pkg/solver/BlockProductsTest.cpp
  pkg/solver/InteriorPointSolverTest.cpp
  pkg/solver/JamReleaseTest.cpp
  pkg/solver/LinearSolverTest.cpp
  pkg/solver/OrthantTest.cpp
  pkg/solver/SecondOrderConeTest.cpp
  pkg/solver/ConicSolverTest.cpp
  pkg/solver/StoredProblemsTest.cpp
  pkg/util/PackingTest.cpp
  pkg/util/SpherePackingTest.cpp
  pkg/util/TwoThreadsTest.cpp
)
target_include_directories(gcd_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/pkg)
target_link_libraries(gcd_core_tests PRIVATE gcd_core gcd_cholmod GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(gcd_core_tests PRIVATE GCD_PROBLEM_DIR="${CMAKE_CURRENT_SOURCE_DIR}/pkg/solver/problems")
gtest_discover_tests(gcd_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")

# Counts heap allocations by interposing malloc: an executable of its own.
add_executable(gcd_allocation_tests pkg/solver/AllocationTest.cpp)
target_include_directories(gcd_allocation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/pkg)
target_link_libraries(gcd_allocation_tests PRIVATE gcd_core GTest::gtest_main)
gtest_discover_tests(gcd_allocation_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")

if(GCD_BUILD_PYTHON)
  # Integration tests with real YADE (Debian's yade-double Python package) and the gcd package of this build.
  set(GCD_YADE_PY /usr/lib/x86_64-linux-gnu/yade-double/py CACHE PATH "YADE's Python directory")
  set(GCD_PY_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/py:${GCD_YADE_PY};OMP_NUM_THREADS=1;GCD_SOLVE=$<TARGET_FILE:gcd-solve>")
  add_test(NAME python_integration
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_integration PROPERTIES ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 600)
  # The column-collapse example end to end on a small column (the full one is the README demo).
  add_test(NAME example_column_collapse_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/column_collapse.py
                   --out ${CMAKE_BINARY_DIR}/test-output/column --particles 150 --steps 10)
  set_tests_properties(example_column_collapse_small PROPERTIES ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300)
  add_test(NAME example_biaxial_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/biaxial.py
                   --out ${CMAKE_BINARY_DIR}/test-output/biaxial --particles 200 --steps 10 --strain 0.02)
  set_tests_properties(example_biaxial_small PROPERTIES ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300)
  add_test(NAME example_column_nonassociated_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/column_nonassociated.py
                   --out ${CMAKE_BINARY_DIR}/test-output/column_nonassociated --particles 120 --steps-list 10
                   --acceptable-tolerance 0.99 --stall-iterations 50)
  set_tests_properties(example_column_nonassociated_small PROPERTIES ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300)
  add_test(NAME example_lube_runout_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/lube_runout.py
                   --out ${CMAKE_BINARY_DIR}/test-output/lube --particles 100 --aspects 1 2 --steps 10
                   --max-extension 0 --min-width-grains 0 --acceptable-tolerance 0.99 --stall-iterations 50
                   --etas 0 0.2)
  set_tests_properties(example_lube_runout_small PROPERTIES ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300)
  add_test(NAME example_biaxial_nonassociated_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/biaxial_nonassociated.py
                   --out ${CMAKE_BINARY_DIR}/test-output/biaxial_nonassociated --particles 150 --steps 10
                   --strain 0.02 --dilations -1 0.01 0)
  set_tests_properties(example_biaxial_nonassociated_small PROPERTIES ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300)
  add_test(NAME example_compare_soft_dem_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/compare_soft_dem.py
                   --out ${CMAKE_BINARY_DIR}/test-output/compare --particles 100 --steps 40 --max-tbar 3
                   --youngs 1e7 --max-soft-steps 3000 --biaxial-particles 100 --biaxial-steps 5
                   --soft-laws viscoelastic hertz-mindlin hertz-mindlin:eta rolling cundall-strack
                   --biaxial-max-soft-steps 2000)
  set_tests_properties(example_compare_soft_dem_small PROPERTIES ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300)
  # One impact and a short hop; it fails if gcd's Coulomb impact is more than 2 % of V off the rigid answer
  # (measured 0.9 %: the default tangential spring keeps part of the impulse; rigid, the core test is exact).
  add_test(NAME example_impact_bump_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/impact_bump.py
                   --out ${CMAKE_BINARY_DIR}/test-output/impact --mus 0.05 0.5 --dts 1e-3 --youngs 1e6
                   --travel-time 0.01 --max-coulomb-deviation 0.02)
  set_tests_properties(example_impact_bump_small PROPERTIES ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300)
  # The 3D examples on small scenes; each must end without a failed step.
  add_test(NAME example_column_collapse_3d_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/column_collapse_3d.py
                   --out ${CMAKE_BINARY_DIR}/test-output/column3d --particles 150 --tbar-max 0.6 --densify-steps 5)
  add_test(NAME example_lube_runout_3d_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/lube_runout_3d.py
                   --out ${CMAKE_BINARY_DIR}/test-output/lube3d --particles 150 --aspects 1 --dilations -1 0
                   --etas 0.1 --jobs 2 -- --tbar-max 0.4 --densify-steps 5)
  add_test(NAME example_channel_collapse_3d_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/channel_collapse_3d.py
                   --out ${CMAKE_BINARY_DIR}/test-output/channel3d --particles 150 --tbar-max 0.6 --densify-steps 5)
  add_test(NAME example_triaxial_3d_small
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/triaxial_3d.py
                   --out ${CMAKE_BINARY_DIR}/test-output/triaxial3d --particles 120 --steps 5 --strain 0.01
                   --compression-steps 20 --soft-max-steps 5000)
  set_tests_properties(example_column_collapse_3d_small example_channel_collapse_3d_small PROPERTIES
                       ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300 PASS_REGULAR_EXPRESSION "\"failed_steps\": 0")
  # Every case reported, none with a failed step.
  set_tests_properties(example_lube_runout_3d_small PROPERTIES ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "run-out" FAIL_REGULAR_EXPRESSION "[1-9][0-9]* failed")
  set_tests_properties(example_triaxial_3d_small PROPERTIES
                       ENVIRONMENT "${GCD_PY_ENV}" TIMEOUT 300 PASS_REGULAR_EXPRESSION "\"failed_steps\": 0")
endif()
if(GCD_BUILD_BENCH)
  add_test(NAME bench_smoke_3d COMMAND gcd-bench --dimension 3 --particles 300)
  set_tests_properties(bench_smoke_3d PROPERTIES PASS_REGULAR_EXPRESSION "\"status\": \"solved\"")
  add_test(NAME bench_smoke COMMAND gcd-bench --particles 300)
  set_tests_properties(bench_smoke PROPERTIES PASS_REGULAR_EXPRESSION "\"status\": \"solved\"")
  add_test(NAME bench_smoke_warm_up COMMAND gcd-bench --particles 300 --warm-up)
  set_tests_properties(bench_smoke_warm_up PROPERTIES PASS_REGULAR_EXPRESSION "\"status\": \"solved\".*\"warm_up\": true")
  add_test(NAME solve_stored_column COMMAND gcd-solve ${CMAKE_CURRENT_SOURCE_DIR}/pkg/solver/problems/column_1500_step10.json)
  set_tests_properties(solve_stored_column PROPERTIES PASS_REGULAR_EXPRESSION "\"status\": \"solved\", \"iterations\": 11,")
endif()
