if(NOT TARGET foliate::compare)
  return()
endif()
foliate_add_test(test_compare SOURCES test_compare.cpp LIBS foliate::compare foliate::mesh foliate::metrics
                 nlohmann_json::nlohmann_json)
