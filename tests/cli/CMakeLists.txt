# The command-line contract (docs/cli.md), checked by running the built foliate binary as a user would.
foliate_add_test(test_cli SOURCES test_cli.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_cli foliate)
target_compile_definitions(test_cli PRIVATE FOLIATE_TOOL="$<TARGET_FILE:foliate>")
# docs/batch.md's Slurm array script and GNU parallel recipe, run for real (Debian's parallel).
add_test(NAME batch_recipes COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/test_batch_recipes.sh" "$<TARGET_FILE:foliate>"
                                    "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/tmp_batch_recipes")
set_tests_properties(batch_recipes PROPERTIES LABELS batch)
# The same array script under a private single-node Slurm (controller, node, munge): slow, as the packages
# come only with FOLIATE_SLOW=1 scripts/setup (docs/batch.md).
add_test(NAME slurm_array COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_array.sh" "$<TARGET_FILE:foliate>"
                                  "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/tmp_slurm_array")
set_tests_properties(slurm_array PROPERTIES LABELS "slow;batch" TIMEOUT 600)
# foliate batch for real: a failed input, the summaries against the reports, a rerun, duplicate names, a crash
# and an interrupt (docs/batch.md).
add_test(NAME batch_command COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/test_batch.sh" "$<TARGET_FILE:foliate>"
                                    "${CMAKE_CURRENT_BINARY_DIR}/tmp_batch_command")
set_tests_properties(batch_command PROPERTIES LABELS batch TIMEOUT 120)
