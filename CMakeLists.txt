cmake_minimum_required(VERSION 3.18)
project(gcd VERSION 0.1.0 LANGUAGES CXX)

# gcd: implicit granular contact dynamics (Krabbenhoft et al. 2012) for YADE.
# Everything comes from Debian packages; nothing is downloaded at build time.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GCD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GCD_BUILD_BENCH "Build bench/gcd-bench" ON)
option(GCD_BUILD_PYTHON "Build the Boost.Python module and the gcd package for YADE" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)  # stored problems (pkg/solver/ProblemIO)
# CGAL's GMPXX support declares ::gcd(), which clashes with our namespace gcd: use CGAL's own GMP wrappers.
set(CGAL_WITH_GMPXX OFF CACHE BOOL "Use CGAL with GMPXX" FORCE)
find_package(CGAL REQUIRED)

# SuiteSparse 5.x on Debian ships no CMake config for CHOLMOD: find it by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(KLU_LIBRARY klu REQUIRED)
find_library(BTF_LIBRARY btf REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(COLAMD_LIBRARY colamd REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
# The BLAS CHOLMOD itself calls (libsuitesparse-dev depends on a libblas.so): the dense kernels of the
# multifrontal factorisations (pkg/solver/Multifrontal.cpp).
find_library(BLAS_LIBRARY blas REQUIRED)
# libgomp (linked only, no -fopenmp: gcd's own code stays serial) to keep CHOLMOD's OpenMP loop serial
# (pkg/solver/CholmodSolver.cpp).
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)  # the two threads of gcd's own factorisations (SolverSettings::threads)
add_library(gcd_cholmod INTERFACE)
target_include_directories(gcd_cholmod INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(gcd_cholmod INTERFACE ${KLU_LIBRARY} ${BTF_LIBRARY} ${UMFPACK_LIBRARY} ${CHOLMOD_LIBRARY}
                      ${AMD_LIBRARY} ${COLAMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY} ${BLAS_LIBRARY}
                      ${OpenMP_CXX_LIBRARIES} Threads::Threads)

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -Wno-unused-parameter)
endif()

if(GCD_BUILD_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
endif()

add_subdirectory(pkg)
if(GCD_BUILD_PYTHON)
  add_subdirectory(engines)
endif()

if(GCD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GCD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
