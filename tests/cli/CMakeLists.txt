# The command-line contract (docs/cli.md), checked by running the built foliate binary as a user would.
foliate_add_test(test_cli SOURCES test_cli.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_cli foliate)
target_compile_definitions(test_cli PRIVATE FOLIATE_TOOL="$<TARGET_FILE:foliate>")
