# cmake -DINPUT=file -DOUTPUT=file.cpp -DNAME=symbol -P embed_asset.cmake
# Writes a .cpp defining std::string_view foliate::detail::NAME() holding the bytes of INPUT as one raw
# string literal (no escaping to get wrong, and compiling it is fast).
file(READ "${INPUT}" content)
set(delimiter "foliate_asset")
string(FIND "${content}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "embed_asset: ${INPUT} contains the raw-string delimiter ${delimiter}")
endif()
string(LENGTH "${content}" length)
set(source "// Generated from ${INPUT} by embed_asset.cmake: do not edit.\n#include <string_view>\n\n")
string(APPEND source "namespace foliate::detail {\n\nstd::string_view ${NAME}() {\n")
string(APPEND source "  static const char text[] = R\"${delimiter}(${content})${delimiter}\";\n")
string(APPEND source "  static_assert(sizeof text == ${length} + 1, \"embedded asset size\");\n")
string(APPEND source "  return std::string_view(text, sizeof text - 1);\n}\n\n")
string(APPEND source "}  // namespace foliate::detail\n")
file(WRITE "${OUTPUT}.tmp" "${source}")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
