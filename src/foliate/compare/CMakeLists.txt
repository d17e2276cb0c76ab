if(NOT TARGET foliate::pipeline)
  message(STATUS "foliate: compare not built yet (foliate::pipeline missing)")
  return()
endif()
add_library(foliate_compare compare.cpp)
add_library(foliate::compare ALIAS foliate_compare)
target_link_libraries(foliate_compare PUBLIC foliate::pipeline foliate::metrics
                      PRIVATE foliate::core foliate::mesh nlohmann_json::nlohmann_json $<BUILD_INTERFACE:foliate_warnings>)
