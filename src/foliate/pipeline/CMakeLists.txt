add_library(foliate_pipeline foliation.cpp report.cpp run_folder.cpp inspect.cpp)
add_library(foliate::pipeline ALIAS foliate_pipeline)
target_link_libraries(foliate_pipeline PUBLIC foliate::leaves foliate::fem foliate::levelset foliate::input foliate::mesh
                      PRIVATE foliate::metrics foliate::remesh nlohmann_json::nlohmann_json $<BUILD_INTERFACE:foliate_warnings>)
