# The installed package: install the build into a prefix under the build tree, then configure, build and run
# a consumer project (consumer/) that sees only that prefix, and configure it again with OpenVDB's Find module
# elsewhere than where this build found it.
add_test(NAME package
         COMMAND "${CMAKE_COMMAND}" -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DCONSUMER=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
                 -DGENERATOR=${CMAKE_GENERATOR} -DLAUNCHER=${FOLIATE_CCACHE}
                 -DOPENVDB_MODULE_DIR=${FOLIATE_OPENVDB_MODULE_DIR}
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/consume_install.cmake")
set_tests_properties(package PROPERTIES LABELS package)
