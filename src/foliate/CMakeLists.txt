# One target per stage folder: foliate::<stage>. A backend never links the other backend.
set(FOLIATE_STAGES core mesh input remesh inversion metrics flow leaves fem levelset baseline render pipeline mapping compare)
foreach(stage IN LISTS FOLIATE_STAGES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()

# The umbrella target foliate::foliate: every stage, for consumers of the installed package.
add_library(foliate_all INTERFACE)
add_library(foliate::foliate ALIAS foliate_all)
set_target_properties(foliate_all PROPERTIES EXPORT_NAME foliate)
foreach(stage IN LISTS FOLIATE_STAGES)
  set_target_properties(foliate_${stage} PROPERTIES EXPORT_NAME ${stage})
  target_link_libraries(foliate_all INTERFACE foliate::${stage})
endforeach()

# The installed package (cmake/FoliatePackage.cmake writes its config): the stage libraries and the public
# headers. detail/ headers are internal. mesh/cgal_bridge.hpp is left out as well: only .cpp files include it,
# and installing it would make CGAL's headers part of the package's interface for no public function.
set(stage_targets foliate_all)
foreach(stage IN LISTS FOLIATE_STAGES)
  list(APPEND stage_targets foliate_${stage})
endforeach()
install(TARGETS ${stage_targets} EXPORT foliateTargets ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/foliate"
        FILES_MATCHING PATTERN "*.hpp" PATTERN "detail" EXCLUDE PATTERN "cgal_bridge.hpp" EXCLUDE)
