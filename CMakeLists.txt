cmake_minimum_required(VERSION 3.18)
project(spidar VERSION 0.1.0 LANGUAGES CXX)

option(SPIDAR_BUILD_PYTHON "Build the spidar._core Python extension" OFF)
option(SPIDAR_BUILD_TESTS "Build the C++ unit tests (GoogleTest)" ON)
option(SPIDAR_BUILD_BENCH "Build the C++ benchmarks" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer on everything built here (the tests' second
# build, build/asan in scripts/test.sh); a finding aborts the test that hit it.
option(SPIDAR_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# Sources compiled in batches, one translation unit each (cmake/unity.cmake): about half the
# CPU time of a whole build; OFF for edit-compile cycles on one source.
option(SPIDAR_UNITY_BUILD "Compile the sources in batches (one translation unit per batch)" ON)
include(cmake/unity.cmake)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Dependencies: Debian packages (see scripts/install_deps.sh).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom CONFIG REQUIRED)          # no version: Debian 12 ships no version file
find_package(tinyxml2 CONFIG REQUIRED)         # line numbers and the <spidar_rotor> extension
find_package(NLopt CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)  # double precision

if(TARGET NLopt::nlopt_cxx)
  set(SPIDAR_NLOPT_TARGET NLopt::nlopt_cxx)
else()
  set(SPIDAR_NLOPT_TARGET NLopt::nlopt)
endif()
if(TARGET tinyxml2::tinyxml2)
  set(SPIDAR_TINYXML2_TARGET tinyxml2::tinyxml2)
else()
  set(SPIDAR_TINYXML2_TARGET tinyxml2)
endif()

if(SPIDAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(cpp)

if(SPIDAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(SPIDAR_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(SPIDAR_BUILD_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  add_subdirectory(python/bindings)
endif()
