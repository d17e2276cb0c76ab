# Run by the ctest "package" (cmake -P): installs BUILD_DIR into WORK/prefix, checks that the installed
# package names neither the source nor the build tree nor the folder where the build found OpenVDB's Find
# module (OPENVDB_MODULE_DIR, Debian's), builds and runs CONSUMER against the prefix alone, and configures it
# again with that module under another prefix (OpenVDB_ROOT), and under none.
set(prefix "${WORK}/prefix")
file(REMOVE_RECURSE "${WORK}")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package test: '${ARGN}' failed (${rc})")
  endif()
endfunction()

run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")

# A path into the checkout, the build or Debian's OpenVDB module folder would let the consumer work here and
# fail on any other machine.
file(GLOB_RECURSE cmake_files "${prefix}/*.cmake")
foreach(f IN LISTS cmake_files)
  file(READ "${f}" text)
  foreach(forbidden IN ITEMS "${SOURCE_DIR}" "${BUILD_DIR}" "${OPENVDB_MODULE_DIR}" node_modules)
    string(FIND "${text}" "${forbidden}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "package test: ${f} names ${forbidden}")
    endif()
  endforeach()
endforeach()
# The public headers keep CGAL and OpenVDB to the .cpp files (docs/architecture.md, "Plain data").
file(GLOB_RECURSE headers "${prefix}/include/*.hpp")
foreach(h IN LISTS headers)
  file(STRINGS "${h}" third_party REGEX "#include <(CGAL|openvdb)/")
  if(third_party)
    message(FATAL_ERROR "package test: ${h} includes ${third_party}")
  endif()
endforeach()
foreach(absent IN ITEMS include/foliate/mesh/cgal_bridge.hpp include/foliate/levelset/detail/domain.hpp)
  if(EXISTS "${prefix}/${absent}")
    message(FATAL_ERROR "package test: ${absent} is installed but is no public header")
  endif()
endforeach()
foreach(present IN ITEMS bin/foliate include/foliate/pipeline/foliation.hpp lib/cmake/foliate/foliateConfig.cmake
                         lib/cmake/foliate/foliateConfigVersion.cmake)
  if(NOT EXISTS "${prefix}/${present}")
    message(FATAL_ERROR "package test: ${present} is not installed")
  endif()
endforeach()

set(launcher)
if(LAUNCHER)
  set(launcher "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}")
endif()
set(configure "${CMAKE_COMMAND}" -S "${CONSUMER}" -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF "-DFOLIATE_EXPECTED_PREFIX=${prefix}")
run(${configure} -B "${WORK}/consumer" ${launcher})
run("${CMAKE_COMMAND}" --build "${WORK}/consumer" -j 1)
run("${WORK}/consumer/consumer" "${WORK}/viewer.html")
run("${prefix}/bin/foliate" --version)

# OpenVDB under a prefix of its own, as on a machine where it was built from source: the same Find module
# (the module must match its OpenVDB) copied to PREFIX/lib/cmake/OpenVDB. With OpenVDB_ROOT naming that prefix,
# the package must take the module from there.
set(vdb "${WORK}/openvdb")
file(COPY "${OPENVDB_MODULE_DIR}/" DESTINATION "${vdb}/lib/cmake/OpenVDB")
run(${configure} -B "${WORK}/consumer-vdb" "-DOpenVDB_ROOT=${vdb}")
file(STRINGS "${WORK}/consumer-vdb/CMakeCache.txt" used REGEX "^FOLIATE_OPENVDB_MODULE_DIR:")
if(NOT used STREQUAL "FOLIATE_OPENVDB_MODULE_DIR:PATH=${vdb}/lib/cmake/OpenVDB")
  message(FATAL_ERROR "package test: with OpenVDB_ROOT=${vdb} the package used ${used}")
endif()
# An OpenVDB_ROOT without the module is an error that names the variables to set, not a silent fallback.
execute_process(COMMAND ${configure} -B "${WORK}/consumer-novdb" "-DOpenVDB_ROOT=${WORK}/nowhere"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(rc EQUAL 0 OR NOT out MATCHES "Set OpenVDB_ROOT" OR NOT out MATCHES "FOLIATE_OPENVDB_MODULE_DIR")
  message(FATAL_ERROR "package test: with no FindOpenVDB.cmake under OpenVDB_ROOT, configuring gave ${rc}:\n${out}")
endif()
