# The Python module's tests (pytest), run against the module in the build tree through PYTHONPATH.
if(NOT TARGET foliate_python)
  return()
endif()
add_test(NAME python COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}")
# No bytecode: the test file's __pycache__ would land in the source tree.
set_tests_properties(python PROPERTIES LABELS python
                     ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:foliate_python>;PYTHONDONTWRITEBYTECODE=1")
