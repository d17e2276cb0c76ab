foliate_add_test(test_flow_driver SOURCES test_driver.cpp LIBS foliate::flow foliate::leaves)
foliate_add_test(test_flow_checkpoint SOURCES test_checkpoint.cpp LIBS foliate::flow)
foliate_add_test(test_flow_option_table SOURCES test_option_table.cpp LIBS foliate::fem foliate::levelset)
