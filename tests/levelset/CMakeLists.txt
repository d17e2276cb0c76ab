foliate_add_test(test_levelset SOURCES test_potential_solver.cpp test_levelset_flow.cpp
                 LIBS foliate::levelset foliate::flow foliate::metrics foliate::inversion foliate::mesh)
