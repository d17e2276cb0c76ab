# Every dependency comes from a Debian 12 package through find_package. A missing one stops
# configuration with the name of the apt package that provides it (scripts/setup installs them all).

macro(foliate_require found package)
  if(NOT ${found})
    message(FATAL_ERROR "foliate: missing dependency; install the Debian package '${package}' "
                        "(scripts/setup installs everything: sudo scripts/setup)")
  endif()
endmacro()

find_package(Eigen3 3.4 QUIET NO_MODULE)
foliate_require(Eigen3_FOUND libeigen3-dev)

find_package(TBB QUIET CONFIG)
foliate_require(TBB_FOUND libtbb-dev)

find_package(CGAL QUIET)
foliate_require(CGAL_FOUND libcgal-dev)

# OpenVDB ships only a Find module, looked up by FoliateOpenVDB.cmake, and that module needs Boost.Iostreams.
find_package(Boost 1.74 QUIET COMPONENTS iostreams)
foliate_require(Boost_FOUND libboost-iostreams-dev)
include(FoliateOpenVDB)
foliate_require(FOLIATE_OPENVDB_MODULE_DIR libopenvdb-dev)
list(APPEND CMAKE_MODULE_PATH "${FOLIATE_OPENVDB_MODULE_DIR}")
find_package(OpenVDB QUIET)
foliate_require(OpenVDB_FOUND libopenvdb-dev)

find_package(CLI11 QUIET CONFIG)
foliate_require(CLI11_FOUND libcli11-dev)

find_package(nlohmann_json 3.10 QUIET CONFIG)
foliate_require(nlohmann_json_FOUND nlohmann-json3-dev)

find_package(PNG QUIET)
foliate_require(PNG_FOUND libpng-dev)

include(FoliateCholmod)
foliate_require(CHOLMOD_INCLUDE_DIR libsuitesparse-dev)
foliate_require(CHOLMOD_LIBRARY libsuitesparse-dev)

# Spectra is header-only and installs a CMake config.
find_package(Spectra QUIET CONFIG)
foliate_require(Spectra_FOUND libspectra-dev)

# The Python module (python/) is built for Debian's interpreter: python3-numpy and python3-pytest are installed
# for it, not for an interpreter that comes first on PATH (pyenv).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the foliate module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 QUIET CONFIG)
option(FOLIATE_BUILD_PYTHON "Build the Python module foliate (pybind11)" ${pybind11_FOUND})
if(FOLIATE_BUILD_PYTHON)
  foliate_require(pybind11_FOUND "python3-pybind11 pybind11-dev python3-dev")
endif()

if(FOLIATE_BUILD_TESTS)
  find_package(Catch2 2 QUIET CONFIG)
  foliate_require(Catch2_FOUND catch2)
endif()
if(FOLIATE_BUILD_BENCHMARKS)
  find_package(benchmark QUIET CONFIG)
  foliate_require(benchmark_FOUND libbenchmark-dev)
endif()
