# GoogleTest suite. Laid out like include/proxima: tests/<module>/test_<header>.cpp, one executable
# per file. Each module folder has its own CMakeLists.txt calling proxima_add_test().
find_package(GTest REQUIRED)
include(GoogleTest)

set(PROXIMA_HAVE_ROBOTS OFF)
if(EXISTS "${PROXIMA_ROBOTS_DIR}/talos/urdf/talos_reduced.urdf"
   AND EXISTS "${PROXIMA_ROBOTS_DIR}/hrp2/derived/hrp2_klampt_derived.urdf")
  set(PROXIMA_HAVE_ROBOTS ON)
else()
  message(WARNING "PROXIMA_ROBOTS_DIR='${PROXIMA_ROBOTS_DIR}' has no talos/ and hrp2/ URDF data: "
                  "the tests that compare the robot models with their URDF are not built. "
                  "Set -DPROXIMA_ROBOTS_DIR=<path to shared/robots>.")
endif()
# urdfdom (liburdfdom-dev) reads the URDFs for the independent reference model (kinematics/urdf_reference.hpp).
find_package(urdfdom CONFIG QUIET)

# proxima_add_test(<name> <source>... [LIBS <lib>...] [NEEDS_ROBOTS] [NEEDS_URDFDOM] [TIMEOUT <s>])
function(proxima_add_test name)
  cmake_parse_arguments(ARG "NEEDS_ROBOTS;NEEDS_URDFDOM" "TIMEOUT" "LIBS" ${ARGN})
  if(ARG_NEEDS_ROBOTS AND NOT PROXIMA_HAVE_ROBOTS)
    return()
  endif()
  if(ARG_NEEDS_URDFDOM AND NOT TARGET urdfdom::urdfdom_model)
    message(WARNING "urdfdom not found: test ${name} is not built (apt-get install liburdfdom-dev)")
    return()
  endif()
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE proxima::proxima proxima_warnings GTest::gtest GTest::gtest_main
                                        ${ARG_LIBS})
  if(ARG_NEEDS_URDFDOM)
    target_link_libraries(${name} PRIVATE urdfdom::urdfdom_model)
  endif()
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_compile_definitions(${name} PRIVATE PROXIMA_ROBOTS_DIR="${PROXIMA_ROBOTS_DIR}"
                                             PROXIMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()

# PROXIMA_TEST_MODULES: a list of test folders to build (e.g. "core;kinematics"); empty builds all.
set(PROXIMA_TEST_MODULES "" CACHE STRING "Test folders to build (semicolon list); empty: all")
file(GLOB _module_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
list(SORT _module_dirs)
foreach(_dir ${_module_dirs})
  get_filename_component(_name "${_dir}" NAME)
  set(_wanted ON)
  if(PROXIMA_TEST_MODULES AND NOT _name IN_LIST PROXIMA_TEST_MODULES)
    set(_wanted OFF)
  endif()
  if(_wanted AND IS_DIRECTORY "${_dir}" AND EXISTS "${_dir}/CMakeLists.txt" AND NOT _name STREQUAL "package")
    add_subdirectory(${_dir})
  endif()
endforeach()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/package/CMakeLists.txt")
  add_subdirectory(package)
endif()
