execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                OUTPUT_VARIABLE FOLIATE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FOLIATE_GIT_COMMIT)
  set(FOLIATE_GIT_COMMIT unknown)
endif()
add_library(foliate_core core.cpp atomic_file.cpp memory_bound.cpp sha256.cpp)
add_library(foliate::core ALIAS foliate_core)
# Headers are included as "foliate/<stage>/x.hpp" from src/ here and from include/ once installed.
target_include_directories(foliate_core PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>"
                                              "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_compile_definitions(foliate_core PRIVATE FOLIATE_VERSION_STRING="${PROJECT_VERSION}"
                                                FOLIATE_GIT_COMMIT="${FOLIATE_GIT_COMMIT}")
target_link_libraries(foliate_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:foliate_warnings>)
