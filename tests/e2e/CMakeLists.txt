# End-to-end: the three stairs examples run with every proxy (ctest fixtures), then
# test_solution_files re-checks what they wrote from the files alone (the whole-body CSVs included).
if(NOT TARGET stairs_hrp2 OR NOT TARGET stairs_hrp2_handrail OR NOT TARGET stairs_talos_handrail)
  message(STATUS "tests/e2e: the stairs examples are not built (PROXIMA_BUILD_EXAMPLES=OFF): skipped")
  return()
endif()
set(_e2e_out "${CMAKE_BINARY_DIR}/e2e")
foreach(_example stairs_hrp2 stairs_hrp2_handrail stairs_talos_handrail)
  foreach(_proxy gmm none box hull)
    # the whole-body check runs on the three gmm plans (test_solution_files replays them): the other
    # plans leave the CoM out of reach at many instants, each costing the IK its relaxed runs (26-54 s
    # each on the Zen 5 host, against the suite's 20-minute budget; tests/wholebody covers the IK itself)
    set(_ik)
    if(NOT _proxy STREQUAL "gmm")
      set(_ik --no-ik)
    endif()
    add_test(NAME e2e.${_example}.${_proxy}
             COMMAND ${_example} --quiet --proxy ${_proxy} ${_ik} --out ${_e2e_out}/${_example}/${_proxy})
    # one fixture for the twelve runs: a list of fixture names would not survive gtest_discover_tests'
    # PROPERTIES (it splits them into arguments, and only the first would be required)
    set_tests_properties(e2e.${_example}.${_proxy} PROPERTIES FIXTURES_SETUP e2e_runs TIMEOUT 300)
  endforeach()
endforeach()
# Determinism: experiment 2's plan again with 1 and with 2 threads for OpenMP and OpenBLAS (CHOLMOD and
# the BLAS it calls), compared by test_solution_files with the default run above, bit for bit; the
# 1-thread run with its whole-body check (whose recoveries draw postures), compared byte for byte.
foreach(_threads 1 2)
  set(_ik)
  if(_threads EQUAL 2)
    set(_ik --no-ik)
  endif()
  add_test(NAME e2e.stairs_hrp2_handrail.threads${_threads}
           COMMAND stairs_hrp2_handrail --quiet ${_ik} --out ${_e2e_out}/determinism/threads${_threads})
  set_tests_properties(e2e.stairs_hrp2_handrail.threads${_threads} PROPERTIES
                       FIXTURES_SETUP e2e_runs TIMEOUT 300
                       ENVIRONMENT "OMP_NUM_THREADS=${_threads};OPENBLAS_NUM_THREADS=${_threads}")
endforeach()
# The randomized campaign (issue #14): 200 perturbed scenarios through the OCP, each bounded in time;
# test_solution_files checks campaign.json (outcomes, time bounds, tolerances).
set(_campaign_runs 200)
if(NOT PROXIMA_TEST_LONG_RUNS)  # under the sanitizers (tests/CMakeLists.txt)
  set(_campaign_runs 40)
endif()
if(TARGET stairs_campaign)
  add_test(NAME e2e.stairs_campaign COMMAND stairs_campaign --quiet --runs ${_campaign_runs}
                                    --out ${_e2e_out}/campaign)
  set_tests_properties(e2e.stairs_campaign PROPERTIES FIXTURES_SETUP e2e_runs TIMEOUT 900)
endif()
# and experiments 1 and 3 with their whole-body checks again, with 1 thread: the same plans and joint
# trajectories
foreach(_example stairs_hrp2 stairs_talos_handrail)
  add_test(NAME e2e.${_example}.threads1
           COMMAND ${_example} --quiet --out ${_e2e_out}/determinism/${_example}_threads1)
  set_tests_properties(e2e.${_example}.threads1 PROPERTIES FIXTURES_SETUP e2e_runs TIMEOUT 300
                       ENVIRONMENT "OMP_NUM_THREADS=1;OPENBLAS_NUM_THREADS=1")
endforeach()
add_executable(test_solution_files test_solution_files.cpp)
target_link_libraries(test_solution_files PRIVATE proxima::proxima proxima_warnings GTest::gtest GTest::gtest_main)
target_include_directories(test_solution_files PRIVATE "${PROJECT_SOURCE_DIR}/tests")
target_compile_definitions(test_solution_files PRIVATE PROXIMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                       PROXIMA_ROBOTS_DIR="${PROXIMA_ROBOTS_DIR}"
                                                       PROXIMA_E2E_DIR="${_e2e_out}"
                                                       PROXIMA_CAMPAIGN_RUNS=${_campaign_runs})
proxima_test_build_flags(test_solution_files)
gtest_discover_tests(test_solution_files DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED e2e_runs)
