foliate_add_test(test_pipeline SOURCES test_report.cpp test_foliation.cpp LIBS foliate::pipeline foliate::mesh nlohmann_json::nlohmann_json)
