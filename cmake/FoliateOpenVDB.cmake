# OpenVDB installs no package config, only a Find module (FindOpenVDB.cmake, with its helpers beside it) in
# <prefix>/<libdir>/cmake/OpenVDB, a folder that find_package does not search. This file looks that folder up as
# FOLIATE_OPENVDB_MODULE_DIR (cached) for the build (FoliateDependencies.cmake) and for the installed
# foliateConfig.cmake, whose consumer's OpenVDB may sit under any prefix and libdir; both then add it to
# CMAKE_MODULE_PATH. The module itself, not a copy of it, must be used: it is written for its own OpenVDB's
# version and dependencies. Order: a FOLIATE_OPENVDB_MODULE_DIR given by the user; with OpenVDB_ROOT (variable
# or environment) set, that prefix alone, so another OpenVDB is not picked up silently; otherwise
# CMAKE_MODULE_PATH, then the prefixes of CMAKE_PREFIX_PATH (variable and environment) and the system's.
set(foliate_openvdb_folders)
if(OpenVDB_ROOT)
  set(foliate_openvdb_prefixes "${OpenVDB_ROOT}")
elseif(DEFINED ENV{OpenVDB_ROOT})
  set(foliate_openvdb_prefixes "$ENV{OpenVDB_ROOT}")
else()
  file(TO_CMAKE_PATH "$ENV{CMAKE_PREFIX_PATH}" foliate_openvdb_env_prefixes)
  set(foliate_openvdb_prefixes ${CMAKE_PREFIX_PATH} ${foliate_openvdb_env_prefixes} ${CMAKE_SYSTEM_PREFIX_PATH})
  set(foliate_openvdb_folders ${CMAKE_MODULE_PATH})
endif()
set(foliate_openvdb_libdirs lib lib64)
if(CMAKE_LIBRARY_ARCHITECTURE)
  list(APPEND foliate_openvdb_libdirs "lib/${CMAKE_LIBRARY_ARCHITECTURE}")
endif()
foreach(prefix IN LISTS foliate_openvdb_prefixes)
  foreach(libdir IN LISTS foliate_openvdb_libdirs)
    list(APPEND foliate_openvdb_folders "${prefix}/${libdir}/cmake/OpenVDB")
  endforeach()
endforeach()
find_path(FOLIATE_OPENVDB_MODULE_DIR FindOpenVDB.cmake PATHS ${foliate_openvdb_folders} NO_DEFAULT_PATH
          DOC "folder of OpenVDB's FindOpenVDB.cmake")
set(FOLIATE_OPENVDB_HELP "OpenVDB's FindOpenVDB.cmake was not found (OpenVDB installs it in \
PREFIX/lib/cmake/OpenVDB). Set OpenVDB_ROOT to OpenVDB's install prefix, or FOLIATE_OPENVDB_MODULE_DIR to the \
folder that holds FindOpenVDB.cmake")
unset(foliate_openvdb_prefixes)
unset(foliate_openvdb_env_prefixes)
unset(foliate_openvdb_folders)
unset(foliate_openvdb_libdirs)
