# Fuzzing the readers of outside data (docs/reliability.md#fuzzing). fuzz/harnesses.hpp holds what each
# target does with an input; two ways to run them:
#   - fuzz_replay (with the tests): every seed of the corpora and every input that once broke a reader
#     (fuzz/regressions/<target>/) through the harnesses, as tests fuzz.replay.<target>;
#   - libFuzzer (PROXIMA_BUILD_FUZZERS=ON, clang; preset "fuzz"): executables fuzz_<target> built with
#     -fsanitize=fuzzer,address,undefined, and the target `fuzz`, which runs each from its seeds for
#     PROXIMA_FUZZ_RUNS executions (10^6) or PROXIMA_FUZZ_SECONDS (180 s), whichever comes first, and
#     writes build-fuzz/fuzz/<target>.log.
set(_fuzz_targets gmm_json proxy_json scenario_json)
find_package(urdfdom CONFIG QUIET)
find_package(tinyxml2 CONFIG QUIET)
set(_fuzz_urdf OFF)
if(TARGET urdfdom::urdfdom_model AND TARGET tinyxml2::tinyxml2)
  set(_fuzz_urdf ON)
  list(APPEND _fuzz_targets urdf)
endif()

# The seeds: the hand-written ones of fuzz/corpus/<target>, and the repository's own files.
set(_src "${PROJECT_SOURCE_DIR}")
file(GLOB _seeds_gmm_json "${_src}/data/*/gmm_*.json")
file(GLOB _seeds_proxy_json "${_src}/data/*/box_*.json" "${_src}/data/*/hull_*.json")
file(GLOB _seeds_scenario_json "${_src}/examples/scenarios/*.json")
file(GLOB _seeds_urdf "${_src}/tests/robots/urdf2hpp/*.urdf" "${_src}/tests/robots/urdf2hpp/*.srdf")
foreach(_t ${_fuzz_targets})
  if(IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_t}")  # git keeps no empty folder
    list(PREPEND _seeds_${_t} "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_t}")
  endif()
  if(IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${_t}")
    list(APPEND _seeds_${_t} "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${_t}")
  endif()
endforeach()

function(proxima_fuzz_libs name)
  target_link_libraries(${name} PRIVATE proxima::proxima proxima_warnings)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/examples")
  if(_fuzz_urdf)
    target_link_libraries(${name} PRIVATE urdfdom::urdfdom_model tinyxml2::tinyxml2)
    target_compile_definitions(${name} PRIVATE PROXIMA_FUZZ_WITH_URDF)
  endif()
endfunction()

if(PROXIMA_BUILD_TESTS)
  add_executable(fuzz_replay replay.cpp)
  proxima_fuzz_libs(fuzz_replay)
  if(PROXIMA_TEST_OPTIMIZATION)
    target_compile_options(fuzz_replay PRIVATE ${PROXIMA_TEST_OPTIMIZATION})
  endif()
  foreach(_t ${_fuzz_targets})
    add_test(NAME fuzz.replay.${_t} COMMAND fuzz_replay ${_t} ${_seeds_${_t}})
  endforeach()
endif()

if(PROXIMA_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PROXIMA_BUILD_FUZZERS needs clang (libFuzzer): configure with the 'fuzz' preset "
                        "or -DCMAKE_CXX_COMPILER=clang++-14 (Debian clang-14, libclang-rt-14-dev)")
  endif()
  set(PROXIMA_FUZZ_RUNS 1000000 CACHE STRING "Executions of each fuzz target's run by the target 'fuzz'")
  set(PROXIMA_FUZZ_SECONDS 180 CACHE STRING "The longest run of each fuzz target by the target 'fuzz', s")
  set(_runs)
  foreach(_t ${_fuzz_targets})
    add_executable(fuzz_${_t} fuzz_${_t}.cpp)
    proxima_fuzz_libs(fuzz_${_t})
    target_compile_options(fuzz_${_t} PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined
                                              -fno-sanitize-recover=all)
    target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer,address,undefined)
    list(APPEND _runs COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh" $<TARGET_FILE:fuzz_${_t}> ${_t}
         "${CMAKE_CURRENT_BINARY_DIR}" ${PROXIMA_FUZZ_RUNS} ${PROXIMA_FUZZ_SECONDS}
         ${_seeds_${_t}})
  endforeach()
  add_custom_target(fuzz ${_runs} USES_TERMINAL
                    COMMENT "Fuzzing each target for ${PROXIMA_FUZZ_RUNS} executions or ${PROXIMA_FUZZ_SECONDS} s (fuzz/run_fuzz.sh)")
endif()
