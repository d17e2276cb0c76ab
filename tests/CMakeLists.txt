# Tests mirror src/: tests/<stage>/ holds the tests of src/foliate/<stage>/.
# Each test executable becomes two ctest entries: the fast cases, and the Catch2 cases tagged [slow]
# under the ctest label "slow" (scripts/test skips them unless FOLIATE_SLOW=1).
add_library(foliate_test_main STATIC test_main.cpp)
target_link_libraries(foliate_test_main PUBLIC Catch2::Catch2 foliate::mesh)
target_compile_definitions(foliate_test_main PUBLIC FOLIATE_DATA_DIR="${FOLIATE_DATA_DIR}"
                                                    FOLIATE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
target_include_directories(foliate_test_main PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")

function(foliate_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE foliate_test_main ${T_LIBS} foliate_warnings)
  add_test(NAME ${name} COMMAND ${name} "~[slow]")
  add_test(NAME ${name}_slow COMMAND ${name} "[slow]")
  set_tests_properties(${name}_slow PROPERTIES LABELS slow)
endfunction()

file(GLOB stage_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir IN LISTS stage_dirs)
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif()
endforeach()
