cmake_minimum_required(VERSION 3.25)
project(oedo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Bit-for-bit reproducibility on one build: no fast-math, no FMA contraction surprises.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

option(OEDO_BUILD_TESTS "Build the GoogleTest suite" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED)
find_path(LBFGSPP_INCLUDE_DIR LBFGS.h PATHS /usr/include REQUIRED)  # liblbfgspp-dev, header-only
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
# oedo's own supernodal factorization calls BLAS and LAPACK itself (libsuitesparse-dev brings both;
# the loaded libraries are Debian's alternatives, OpenBLAS with debian-packages.txt).
find_package(LAPACK REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)

configure_file(include/oedo/version.hpp.in ${CMAKE_BINARY_DIR}/generated/oedo/version.hpp @ONLY)

# The library: physics (model, energy), initial states (build), scenes and files (scene, io),
# and the solvers. The CLI is a thin layer on top.
file(GLOB_RECURSE OEDO_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER OEDO_SOURCES EXCLUDE REGEX "src/cli/")
add_library(oedo_core STATIC ${OEDO_SOURCES})
target_include_directories(oedo_core PUBLIC include ${CMAKE_BINARY_DIR}/generated ${CHOLMOD_INCLUDE_DIR})
target_include_directories(oedo_core SYSTEM PRIVATE ${LBFGSPP_INCLUDE_DIR})
target_include_directories(oedo_core SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(oedo_core PUBLIC Eigen3::Eigen NLopt::nlopt ${HDF5_C_LIBRARIES}
  tomlplusplus::tomlplusplus fmt::fmt OpenMP::OpenMP_CXX ${CHOLMOD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY}
  LAPACK::LAPACK)

file(GLOB_RECURSE OEDO_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(oedo ${OEDO_CLI_SOURCES})
target_link_libraries(oedo PRIVATE oedo_core CLI11::CLI11)

if(OEDO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test executable per room (tests/model, tests/energy, ...), mirroring src/.
  file(GLOB OEDO_TEST_ROOMS LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/tests/*)
  foreach(room_dir ${OEDO_TEST_ROOMS})
    get_filename_component(room ${room_dir} NAME)
    file(GLOB room_sources CONFIGURE_DEPENDS ${room_dir}/*.cpp)
    if(NOT IS_DIRECTORY ${room_dir} OR room STREQUAL "support" OR NOT room_sources)
      continue()
    endif()
    add_executable(test_${room} ${room_sources})
    # src: for the solvers' internal pieces tested on their own (solve/barrier_duals.hpp).
    target_include_directories(test_${room} PRIVATE tests src)
    target_link_libraries(test_${room} PRIVATE oedo_core GTest::gtest_main)
    target_compile_definitions(test_${room} PRIVATE
      OEDO_BINARY="$<TARGET_FILE:oedo>" OEDO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    add_dependencies(test_${room} oedo)
    # ctest runs tests side by side, one per core: BLAS threads (CHOLMOD's supernodal
    # factorization) would then spin against each other (a Newton test took 33.8 s instead of 0.6 s
    # beside two other jobs).
    gtest_discover_tests(test_${room} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
  endforeach()
endif()

# Benchmarks: commands that print tables; never part of the test suite.
add_executable(bench_compaction bench/bench_compaction.cpp)
target_link_libraries(bench_compaction PRIVATE oedo_core CLI11::CLI11)
# One Newton minimization per stored snapshot, with the solver's own counters.
add_executable(bench_newton bench/bench_newton.cpp)
target_include_directories(bench_newton PRIVATE src)
target_link_libraries(bench_newton PRIVATE oedo_core CLI11::CLI11)
# A pressure step's first pass from stored states, per solver variant, side by side.
add_executable(bench_first_pass bench/bench_first_pass.cpp)
target_link_libraries(bench_first_pass PRIVATE oedo_core CLI11::CLI11)
# The kernel benchmark times the Newton solver's private CHOLMOD wrapper too.
add_executable(bench_krylov bench/bench_krylov.cpp)
target_include_directories(bench_krylov PRIVATE src)
target_link_libraries(bench_krylov PRIVATE oedo_core CLI11::CLI11)

add_executable(bench_kernels bench/bench_kernels.cpp)
target_include_directories(bench_kernels PRIVATE src)
target_link_libraries(bench_kernels PRIVATE oedo_core CLI11::CLI11)
# Measured rounding of the residual force against Newton's round-off floor (a private estimate).
add_executable(bench_gradient_noise bench/bench_gradient_noise.cpp)
target_include_directories(bench_gradient_noise PRIVATE src)
target_link_libraries(bench_gradient_noise PRIVATE oedo_core CLI11::CLI11)

# Studies (studies/<name>/): programs that the studies' run.sh scripts build on demand.
add_subdirectory(studies)
