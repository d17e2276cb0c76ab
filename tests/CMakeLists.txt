# Tests mirror src/: tests/<stage>/ holds the tests of src/foliate/<stage>/.
# Each test executable becomes up to three ctest entries: the fast cases, the Catch2 cases tagged [slow]
# under the ctest label "slow" (scripts/test skips them unless FOLIATE_SLOW=1), and the fast cases tagged
# [resources] under the label "resources": they bound a wall time (an interrupt answered within N s) or the
# resident memory (the --max-memory bound), which scripts/test --sanitize leaves out, as the sanitizers'
# slowdown and their quarantine of freed memory would make them tests of the sanitizers.
add_library(foliate_test_main STATIC test_main.cpp)
target_link_libraries(foliate_test_main PUBLIC Catch2::Catch2 foliate::input foliate::mesh)
target_compile_definitions(foliate_test_main PUBLIC FOLIATE_DATA_DIR="${FOLIATE_DATA_DIR}"
                                                    FOLIATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    FOLIATE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
target_include_directories(foliate_test_main PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")

# "-w NoTests" makes an entry whose filter matches no case fail instead of passing on nothing; the _slow and
# _resources entries exist only where a source has such a case. Entries that read data/meshes/ carry the label
# "meshes".
function(foliate_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE foliate_test_main ${T_LIBS} foliate_warnings)
  set(has_fast OFF)
  set(has_slow OFF)
  set(has_resources OFF)
  set(labels "")
  foreach(source IN LISTS T_SOURCES)
    file(READ "${CMAKE_CURRENT_SOURCE_DIR}/${source}" text)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${source}")
    string(REGEX MATCHALL "TEST_CASE\\(\"[^\"]*\"[ \t\r\n]*,[ \t\r\n]*\"[^\"]*\"" cases "${text}")
    if(text MATCHES "real_mesh\\(")
      set(labels meshes)  # reads data/meshes/ (scripts/setup)
    endif()
    foreach(c IN LISTS cases)
      if(c MATCHES "\\[slow\\]")
        set(has_slow ON)
      elseif(c MATCHES "\\[resources\\]")
        set(has_resources ON)
      else()
        set(has_fast ON)
      endif()
    endforeach()
  endforeach()
  if(has_fast)
    add_test(NAME ${name} COMMAND ${name} "~[slow]~[resources]" -w NoTests)
    if(labels)
      set_tests_properties(${name} PROPERTIES LABELS "${labels}")
    endif()
  endif()
  if(has_resources)
    add_test(NAME ${name}_resources COMMAND ${name} "[resources]~[slow]" -w NoTests)
    set_tests_properties(${name}_resources PROPERTIES LABELS "resources;${labels}")
  endif()
  if(has_slow)
    add_test(NAME ${name}_slow COMMAND ${name} "[slow]" -w NoTests)
    set_tests_properties(${name}_slow PROPERTIES LABELS "slow;${labels}")
  endif()
endfunction()

file(GLOB stage_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir IN LISTS stage_dirs)
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif()
endforeach()
