# One target per stage folder: foliate::<stage>. A backend never links the other backend.
set(FOLIATE_STAGES core mesh input remesh inversion metrics flow leaves fem levelset render pipeline mapping compare)
foreach(stage IN LISTS FOLIATE_STAGES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()
