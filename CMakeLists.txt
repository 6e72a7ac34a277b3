cmake_minimum_required(VERSION 3.16)
project(proxima VERSION 0.1.0 DESCRIPTION "Learned CoM feasibility proxies for centroidal multi-contact planning"
        LANGUAGES CXX)

# --- Options: build and install everything only when proxima is the top-level project -------------
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(PROXIMA_MASTER_PROJECT ON)
else()
  set(PROXIMA_MASTER_PROJECT OFF)
endif()
option(PROXIMA_INSTALL "Generate the install and export rules" ${PROXIMA_MASTER_PROJECT})
option(PROXIMA_BUILD_TESTS "Build the GoogleTest suite" ${PROXIMA_MASTER_PROJECT})
option(PROXIMA_BUILD_EXAMPLES "Build the examples and the urdf2hpp converter" ${PROXIMA_MASTER_PROJECT})
option(PROXIMA_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ${PROXIMA_MASTER_PROJECT})
option(PROXIMA_WITH_IPOPT "Build the IPOPT adapter tests and benchmarks when IPOPT is found" ON)
option(PROXIMA_NATIVE "Compile the project's own examples and benchmarks with -march=native (never propagated to users)" ON)
option(PROXIMA_CHECK_MALLOC "Define EIGEN_RUNTIME_NO_MALLOC for users of proxima::proxima" OFF)
option(PROXIMA_BUILD_FUZZERS "Build the libFuzzer targets of the readers and the target 'fuzz' (clang)" OFF)
option(PROXIMA_INIT_NAN "Initialise Eigen matrices with NaN (EIGEN_INITIALIZE_MATRICES_BY_NAN)" OFF)
set(PROXIMA_ROBOTS_DIR "${PROJECT_SOURCE_DIR}/data/robots"
    CACHE PATH "Folder holding talos/ and hrp2/ URDF data, read by the tests and the converter (data/robots/SOURCES.md)")

if(PROXIMA_MASTER_PROJECT AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)

# --- Dependencies (Debian packages) ---------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)
find_package(NLopt CONFIG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(PROXIMA_NLOPT_TARGET NLopt::nlopt_cxx)
else()
  set(PROXIMA_NLOPT_TARGET NLopt::nlopt)
endif()

# --- The header-only library ----------------------------------------------------------------------
add_library(proxima INTERFACE)
add_library(proxima::proxima ALIAS proxima)
target_compile_features(proxima INTERFACE cxx_std_17)
target_include_directories(proxima INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(proxima INTERFACE Eigen3::Eigen SuiteSparse::CHOLMOD ${PROXIMA_NLOPT_TARGET}
                                        nlohmann_json::nlohmann_json)
find_package(Threads REQUIRED)
target_link_libraries(proxima INTERFACE Threads::Threads)
if(PROXIMA_CHECK_MALLOC)
  target_compile_definitions(proxima INTERFACE EIGEN_RUNTIME_NO_MALLOC)
endif()
if(PROXIMA_INIT_NAN)
  target_compile_definitions(proxima INTERFACE EIGEN_INITIALIZE_MATRICES_BY_NAN)
endif()

# Optional IPOPT (Debian coinor-libipopt-dev, found by pkg-config): the adapter header
# proxima/solver/ipopt_adapter.hpp needs it. proxima::ipopt exists in the build tree only; an installed
# proxima leaves linking IPOPT to the user (pkg-config ipopt).
set(PROXIMA_HAVE_IPOPT OFF)
if(PROXIMA_WITH_IPOPT)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
  endif()
  if(IPOPT_FOUND)
    set(PROXIMA_HAVE_IPOPT ON)
    add_library(proxima_ipopt INTERFACE)
    add_library(proxima::ipopt ALIAS proxima_ipopt)
    target_link_libraries(proxima_ipopt INTERFACE proxima PkgConfig::IPOPT)
    target_compile_definitions(proxima_ipopt INTERFACE PROXIMA_HAVE_IPOPT)
    message(STATUS "IPOPT ${IPOPT_VERSION} found: the IPOPT adapter is built")
  else()
    message(STATUS "IPOPT not found: the IPOPT adapter tests and benchmarks are skipped")
  endif()
endif()

# Warnings for the project's own binaries (not propagated to users).
add_library(proxima_warnings INTERFACE)
target_compile_options(proxima_warnings INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>
                                                  # false positives of g++ 12 in Eigen's vectorised reductions
                                                  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
# -march=native for the examples and benchmarks (the tests build for the baseline ISA).
add_library(proxima_native INTERFACE)
if(PROXIMA_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native PROXIMA_HAS_MARCH_NATIVE)
  if(PROXIMA_HAS_MARCH_NATIVE)
    # g++ 12 reports _mm512_undefined_pd() in Eigen's AVX-512 code as uninitialised (a false positive);
    # the tests, built for the baseline ISA, keep the warning.
    target_compile_options(proxima_native INTERFACE -march=native $<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized>)
  endif()
endif()

# --- Install and export ---------------------------------------------------------------------------
if(PROXIMA_INSTALL)
  include(CMakePackageConfigHelpers)
  set(PROXIMA_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/proxima/cmake")
  install(DIRECTORY include/proxima DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS proxima EXPORT proxima-targets)
  install(EXPORT proxima-targets NAMESPACE proxima:: DESTINATION ${PROXIMA_CMAKE_DIR})
  configure_package_config_file(cmake/proxima-config.cmake.in "${PROJECT_BINARY_DIR}/proxima-config.cmake"
                                INSTALL_DESTINATION ${PROXIMA_CMAKE_DIR})
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/proxima-config-version.cmake"
                                   COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES "${PROJECT_BINARY_DIR}/proxima-config.cmake" "${PROJECT_BINARY_DIR}/proxima-config-version.cmake"
                cmake/FindCHOLMOD.cmake DESTINATION ${PROXIMA_CMAKE_DIR})
  install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
  if(EXISTS "${PROJECT_SOURCE_DIR}/data")
    install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/proxima/data)
  endif()
endif()

# --- Binaries -------------------------------------------------------------------------------------
if(PROXIMA_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(PROXIMA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PROXIMA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
# The fuzz targets' harnesses: replayed on their seeds by the tests, fuzzed with PROXIMA_BUILD_FUZZERS.
if(PROXIMA_BUILD_TESTS OR PROXIMA_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
