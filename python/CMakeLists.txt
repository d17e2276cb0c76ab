# The Python module `foliate` (docs/python.md): one pybind11 extension over foliate::pipeline, written to
# build/python/ so that PYTHONPATH=build/python imports it; installed into FOLIATE_PYTHON_INSTALL_DIR.
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
# NO_EXTRAS: no link-time optimization for the module: its work happens in the stage libraries, built without it.
pybind11_add_module(foliate_python MODULE NO_EXTRAS foliate_module.cpp)
set_target_properties(foliate_python PROPERTIES OUTPUT_NAME foliate LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(foliate_python PRIVATE foliate::pipeline foliate::input foliate::mesh foliate_warnings)

# Debian's python3 searches /usr/local/lib/python3.X/dist-packages, so a prefix of /usr/local needs no PYTHONPATH.
set(FOLIATE_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages" CACHE PATH
    "Folder, relative to the install prefix, that receives the Python module")
install(TARGETS foliate_python LIBRARY DESTINATION "${FOLIATE_PYTHON_INSTALL_DIR}")
