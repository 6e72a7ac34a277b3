# GoogleTest suite. Laid out like include/proxima: tests/<module>/test_<header>.cpp. A module's files
# make one executable, compiled as one translation unit (a unity build), so that the headers they share
# (Eigen, the solver, the OCP, the robot models) are compiled once per module rather than once per
# file; a file that counts allocations (support/no_malloc.hpp replaces the global operator new) is an
# executable of its own. Each module folder has its own CMakeLists.txt calling proxima_add_test().
find_package(GTest REQUIRED)
include(GoogleTest)

# The robot data ship with the repository (data/robots, the default PROXIMA_ROBOTS_DIR): a suite that
# silently left out the tests comparing the models with their URDF would pass for the wrong reason.
set(PROXIMA_HAVE_ROBOTS OFF)
if(EXISTS "${PROXIMA_ROBOTS_DIR}/talos/urdf/talos_reduced.urdf"
   AND EXISTS "${PROXIMA_ROBOTS_DIR}/hrp2/derived/hrp2_klampt_derived.urdf")
  set(PROXIMA_HAVE_ROBOTS ON)
else()
  message(FATAL_ERROR "PROXIMA_ROBOTS_DIR='${PROXIMA_ROBOTS_DIR}' has no talos/ and hrp2/ URDF data, which "
                      "the tests compare the robot models with. The repository ships them in data/robots "
                      "(the default); set -DPROXIMA_ROBOTS_DIR=<folder> for another copy, or "
                      "-DPROXIMA_BUILD_TESTS=OFF.")
endif()
# urdfdom (liburdfdom-dev) reads the URDFs for the independent reference model (kinematics/urdf_reference.hpp).
find_package(urdfdom CONFIG QUIET)

# How the test executables are compiled. They run for about 20 s in all (the suite's time is learn_proxy's
# and the stairs examples', which are built with the examples, at -O3), while compiling them at -O3 took
# most of CI's build: each pulls in Eigen, nlohmann's JSON and often the solver, the OCP and the robot
# models. At -O1 g++ 12 compiles them in about 60 % of the time. The results do not depend on it: no -O
# level reassociates floating-point arithmetic, and the tests build for the baseline ISA (no FMA).
set(PROXIMA_TEST_OPTIMIZATION "-O1" CACHE STRING
    "Optimisation flag of the test executables (after the build type's; empty: the build type's own)")
# The suite's long runs at full size: learn_proxy's regeneration of the shipped proxies (compared byte for
# byte) and the 200-scenario campaign. The sanitizer preset turns it off: under ASan and UBSan these runs
# take 10 and 8 minutes instead of 50 and 30 s, so there learn_proxy runs a small problem through the same
# code (2 000 samples, K <= 6; its files are not compared) and the campaign draws 40 scenarios.
option(PROXIMA_TEST_LONG_RUNS "Run learn_proxy and the scenario campaign at full size in the tests" ON)
# One precompiled header for every test executable (the heaviest headers they all parse), built once by
# test_core and reused by the others.
set(PROXIMA_TEST_PCH ON CACHE BOOL "Precompile gtest, Eigen and nlohmann/json once for the tests")
set(_proxima_pch_headers <gtest/gtest.h> <Eigen/Core> <Eigen/Dense> <nlohmann/json.hpp> <algorithm> <array>
                         <cmath> <functional> <map> <memory> <sstream> <string> <vector>)

# proxima_add_test(<name> <source>... [LIBS <lib>...] [NEEDS_ROBOTS] [NEEDS_URDFDOM] [TIMEOUT <s>])
# The optimisation flag and the shared precompiled header of a test executable. A test including
# support/no_malloc.hpp gets no precompiled header: that header must come before Eigen's (it turns
# Eigen's runtime allocation check on).
function(proxima_test_build_flags name)
  if(PROXIMA_TEST_OPTIMIZATION)
    target_compile_options(${name} PRIVATE ${PROXIMA_TEST_OPTIMIZATION})
  endif()
  set(_pch ${PROXIMA_TEST_PCH})
  get_target_property(_sources ${name} SOURCES)
  foreach(_src ${_sources})
    file(READ "${CMAKE_CURRENT_SOURCE_DIR}/${_src}" _text)
    if(_text MATCHES "#include \"support/no_malloc.hpp\"")
      set(_pch OFF)
    endif()
  endforeach()
  if(_pch)
    get_property(_owner GLOBAL PROPERTY PROXIMA_TEST_PCH_OWNER)
    if(_owner)
      target_precompile_headers(${name} REUSE_FROM ${_owner})
    else()
      target_precompile_headers(${name} PRIVATE ${_proxima_pch_headers})
      set_property(GLOBAL PROPERTY PROXIMA_TEST_PCH_OWNER ${name})
    endif()
  endif()
endfunction()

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
  list(LENGTH ARG_UNPARSED_ARGUMENTS _num_sources)
  if(_num_sources GREATER 1)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  target_link_libraries(${name} PRIVATE proxima::proxima proxima_warnings GTest::gtest GTest::gtest_main
                                        ${ARG_LIBS})
  if(ARG_NEEDS_URDFDOM)
    target_link_libraries(${name} PRIVATE urdfdom::urdfdom_model)
  endif()
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_compile_definitions(${name} PRIVATE PROXIMA_ROBOTS_DIR="${PROXIMA_ROBOTS_DIR}"
                                             PROXIMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  proxima_test_build_flags(${name})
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
