# A project outside the foliate tree that uses the installed package (tests/package/consume_install.cmake).
cmake_minimum_required(VERSION 3.20)
project(foliate_consumer LANGUAGES CXX)

find_package(foliate 0.1 REQUIRED)
# The headers must come from the install prefix, not from the checkout that built it.
get_target_property(include_dirs foliate::core INTERFACE_INCLUDE_DIRECTORIES)
if(NOT include_dirs STREQUAL "${FOLIATE_EXPECTED_PREFIX}/include")
  message(FATAL_ERROR "foliate::core includes ${include_dirs}, not ${FOLIATE_EXPECTED_PREFIX}/include")
endif()

# Every installed header, included once: each must compile against the installed tree alone.
file(GLOB_RECURSE headers RELATIVE "${include_dirs}" "${include_dirs}/foliate/*.hpp")
list(TRANSFORM headers REPLACE "(.+)" "#include \"\\1\"")
list(JOIN headers "\n" includes)
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/all_headers.cpp" CONTENT "${includes}\n")

add_executable(consumer main.cpp "${CMAKE_CURRENT_BINARY_DIR}/all_headers.cpp")
target_compile_features(consumer PRIVATE cxx_std_17)
target_link_libraries(consumer PRIVATE foliate::foliate)
