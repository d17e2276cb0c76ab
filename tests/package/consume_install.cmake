# Run by the ctest "package" (cmake -P): installs BUILD_DIR into WORK/prefix, checks that the installed
# package names neither the source nor the build tree, and builds and runs CONSUMER against the prefix alone.
set(prefix "${WORK}/prefix")
file(REMOVE_RECURSE "${WORK}")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package test: '${ARGN}' failed (${rc})")
  endif()
endfunction()

run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")

# A path into the checkout or the build would let the consumer work here and fail on any other machine.
file(GLOB_RECURSE cmake_files "${prefix}/*.cmake")
foreach(f IN LISTS cmake_files)
  file(READ "${f}" text)
  foreach(forbidden IN ITEMS "${SOURCE_DIR}" "${BUILD_DIR}" node_modules)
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
run("${CMAKE_COMMAND}" -S "${CONSUMER}" -B "${WORK}/consumer" -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF "-DFOLIATE_EXPECTED_PREFIX=${prefix}"
    ${launcher})
run("${CMAKE_COMMAND}" --build "${WORK}/consumer" -j 1)
run("${WORK}/consumer/consumer" "${WORK}/viewer.html")
run("${prefix}/bin/foliate" --version)
