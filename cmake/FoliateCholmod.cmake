# CHOLMOD for Eigen's CholmodSupport, as the imported target foliate::cholmod. SuiteSparse 5.12 has no CMake
# config, so it is found by hand; the build (FoliateDependencies.cmake) and the installed foliateConfig.cmake
# both include this file, because the static foliate::fem needs it again when a consumer links.
if(NOT TARGET foliate::cholmod)
  find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(CHOLMOD_LIBRARY cholmod)
  if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
    add_library(foliate::cholmod INTERFACE IMPORTED)
    set_target_properties(foliate::cholmod PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
                                                      INTERFACE_LINK_LIBRARIES "${CHOLMOD_LIBRARY}")
  endif()
endif()
