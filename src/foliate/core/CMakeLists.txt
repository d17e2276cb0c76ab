# The commit is read at every build, not at configure time, which Ninja reruns only when a CMakeLists changes.
add_custom_target(foliate_git_commit
                  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/git_commit.h -P
                          "${PROJECT_SOURCE_DIR}/cmake/FoliateGitCommit.cmake"
                  BYPRODUCTS "${CMAKE_CURRENT_BINARY_DIR}/git_commit.h")
add_library(foliate_core core.cpp atomic_file.cpp memory_bound.cpp sha256.cpp)
add_library(foliate::core ALIAS foliate_core)
# Headers are included as "foliate/<stage>/x.hpp" from src/ here and from include/ once installed.
target_include_directories(foliate_core PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>"
                                              "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_compile_definitions(foliate_core PRIVATE FOLIATE_VERSION_STRING="${PROJECT_VERSION}")
target_include_directories(foliate_core PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(foliate_core foliate_git_commit)
target_link_libraries(foliate_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:foliate_warnings>)
