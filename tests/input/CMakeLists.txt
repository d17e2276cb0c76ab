foliate_add_test(test_input_io SOURCES test_io.cpp LIBS foliate::input)
foliate_add_test(test_input_validate SOURCES test_validate.cpp LIBS foliate::input)
foliate_add_test(test_input_injection SOURCES test_injection.cpp LIBS foliate::input)
foliate_add_test(test_input_fuzz_inputs SOURCES test_fuzz_inputs.cpp LIBS foliate::input)
