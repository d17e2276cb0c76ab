foliate_add_test(test_flow_driver SOURCES test_driver.cpp LIBS foliate::flow foliate::leaves)
