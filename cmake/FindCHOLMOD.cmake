# FindCHOLMOD.cmake: finds SuiteSparse's CHOLMOD and defines the imported target SuiteSparse::CHOLMOD.
#
# SuiteSparse >= 7 installs its own CMake package (CHOLMODConfig.cmake) with this target; Debian 12's
# SuiteSparse 5.12 installs none. This module first tries that config, then searches by hand.
#
# Result variables: CHOLMOD_FOUND, CHOLMOD_INCLUDE_DIR, CHOLMOD_LIBRARIES, CHOLMOD_VERSION.
# Hints: CHOLMOD_ROOT or SuiteSparse_ROOT.

if(TARGET SuiteSparse::CHOLMOD)
  set(CHOLMOD_FOUND TRUE)
  return()
endif()

find_package(CHOLMOD CONFIG QUIET)
if(TARGET SuiteSparse::CHOLMOD)
  set(CHOLMOD_FOUND TRUE)
  return()
endif()

find_path(CHOLMOD_INCLUDE_DIR NAMES cholmod.h PATH_SUFFIXES suitesparse include/suitesparse
          HINTS ${CHOLMOD_ROOT} ${SuiteSparse_ROOT} ENV CHOLMOD_ROOT)
find_library(CHOLMOD_LIBRARY NAMES cholmod HINTS ${CHOLMOD_ROOT} ${SuiteSparse_ROOT} PATH_SUFFIXES lib)
# CHOLMOD's static dependencies are needed only when linking the static archive; the shared library
# brings them itself, but we name them so that a static link works too.
foreach(_dep amd camd colamd ccolamd suitesparseconfig)
  string(TOUPPER ${_dep} _DEP)
  find_library(CHOLMOD_${_DEP}_LIBRARY NAMES ${_dep} HINTS ${CHOLMOD_ROOT} ${SuiteSparse_ROOT} PATH_SUFFIXES lib)
  mark_as_advanced(CHOLMOD_${_DEP}_LIBRARY)
endforeach()

if(CHOLMOD_INCLUDE_DIR AND EXISTS "${CHOLMOD_INCLUDE_DIR}/cholmod_core.h")
  file(STRINGS "${CHOLMOD_INCLUDE_DIR}/cholmod_core.h" _ver REGEX "^#define CHOLMOD_(MAIN|SUB|SUBSUB)_VERSION")
  string(REGEX REPLACE ".*MAIN_VERSION[ \t]+([0-9]+).*" "\\1" _maj "${_ver}")
  string(REGEX REPLACE ".*SUB_VERSION[ \t]+([0-9]+).*SUBSUB.*" "\\1" _min "${_ver}")
  string(REGEX REPLACE ".*SUBSUB_VERSION[ \t]+([0-9]+).*" "\\1" _pat "${_ver}")
  set(CHOLMOD_VERSION "${_maj}.${_min}.${_pat}")
elseif(CHOLMOD_INCLUDE_DIR AND EXISTS "${CHOLMOD_INCLUDE_DIR}/cholmod.h")
  file(STRINGS "${CHOLMOD_INCLUDE_DIR}/cholmod.h" _ver REGEX "^#define CHOLMOD_(MAIN|SUB|SUBSUB)_VERSION")
  string(REGEX REPLACE ".*MAIN_VERSION[ \t]+([0-9]+).*" "\\1" _maj "${_ver}")
  set(CHOLMOD_VERSION "${_maj}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CHOLMOD REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR
                                  VERSION_VAR CHOLMOD_VERSION)

if(CHOLMOD_FOUND)
  set(CHOLMOD_LIBRARIES ${CHOLMOD_LIBRARY})
  add_library(SuiteSparse::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::CHOLMOD PROPERTIES IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
                                                        INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")
  get_filename_component(_ext "${CHOLMOD_LIBRARY}" EXT)
  if(_ext STREQUAL ".a")
    set(_deps)
    foreach(_dep AMD CAMD COLAMD CCOLAMD SUITESPARSECONFIG)
      if(CHOLMOD_${_dep}_LIBRARY)
        list(APPEND _deps "${CHOLMOD_${_dep}_LIBRARY}")
      endif()
    endforeach()
    set_property(TARGET SuiteSparse::CHOLMOD APPEND PROPERTY INTERFACE_LINK_LIBRARIES ${_deps})
  endif()
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY)
