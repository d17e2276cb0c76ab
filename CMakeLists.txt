cmake_minimum_required(VERSION 3.20)
project(foliate VERSION 0.1.0 LANGUAGES CXX)

option(FOLIATE_BUILD_TESTS "Build the Catch2 test suite" ON)
option(FOLIATE_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" OFF)
# FOLIATE_BUILD_PYTHON (the Python module) is declared in FoliateDependencies.cmake: it is ON when pybind11 is found.
option(FOLIATE_SANITIZE "Build every target with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FOLIATE_BUILD_FUZZERS "Build the libFuzzer targets of the mesh readers (needs clang)" OFF)
set(FOLIATE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data" CACHE PATH
    "Folder holding the real test meshes unpacked by scripts/setup (data/meshes/*.off)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # CGAL warns without a build type, and Debug CGAL/Eigen code is far too slow for the tests.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(FOLIATE_CCACHE ccache)
if(FOLIATE_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${FOLIATE_CCACHE}")
endif()

if(FOLIATE_SANITIZE)
  # Directory-wide, so the libraries, tests and tools and the CGAL, Eigen and OpenVDB code they instantiate
  # are all instrumented. -g1 gives the reports line numbers without the size of full debug information.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FoliateDependencies)
include(GNUInstallDirs)
# Static stage libraries: one self-contained binary, and no rpath games in CI.
set(BUILD_SHARED_LIBS OFF)

# Linked by the stage libraries as $<BUILD_INTERFACE:foliate_warnings>: the installed package has no such target.
add_library(foliate_warnings INTERFACE)
target_compile_options(foliate_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)

add_subdirectory(src/foliate)
add_subdirectory(apps/foliate)
if(FOLIATE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(FoliatePackage)

if(FOLIATE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FOLIATE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(FOLIATE_BUILD_FUZZERS)
  add_subdirectory(tests/input/fuzz)
endif()
