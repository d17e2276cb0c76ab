foliate_add_test(test_fem SOURCES test_fem.cpp test_surgery.cpp test_tet_repair.cpp LIBS foliate::fem foliate::flow foliate::metrics foliate::leaves
                 foliate::inversion foliate::pipeline)
