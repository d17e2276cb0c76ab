if(NOT TARGET foliate::pipeline)
  message(STATUS "foliate: command-line tool not built yet (foliate::pipeline missing)")
  return()
endif()
add_executable(foliate main.cpp cli.cpp cmd_inspect.cpp cmd_run.cpp backend_flags.cpp)
target_link_libraries(foliate PRIVATE foliate::pipeline foliate::mesh foliate::inversion foliate::metrics
                      CLI11::CLI11 nlohmann_json::nlohmann_json foliate_warnings)
