add_executable(foliate main.cpp cli.cpp cmd_inspect.cpp cmd_run.cpp cmd_compare.cpp cmd_map.cpp cmd_render.cpp cmd_batch.cpp backend_flags.cpp pictures.cpp)
target_link_libraries(foliate PRIVATE foliate::pipeline foliate::compare foliate::mapping foliate::render
                      foliate::mesh foliate::inversion foliate::metrics
                      CLI11::CLI11 nlohmann_json::nlohmann_json foliate_warnings)
install(TARGETS foliate RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
