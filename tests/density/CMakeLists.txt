# test_gmm (its AutoDiff checks make it the heaviest file of the suite) apart, so that it compiles beside
# the unity build of the others.
proxima_add_test(test_gmm test_gmm.cpp)
proxima_add_test(test_density test_kde.cpp test_fast_exp.cpp test_em.cpp test_kl.cpp test_io.cpp)
proxima_add_test(test_density_no_malloc test_no_malloc.cpp)

# The shipped GMMs (data/<robot>/) are learn_proxy's output with its default arguments: regenerating
# them gives the same bytes. learn_proxy is an example target (examples/ is configured before tests/).
if(TARGET learn_proxy)
  foreach(_robot talos hrp2)
    set(_ref "${PROJECT_SOURCE_DIR}/data/${_robot}")
    if(EXISTS "${_ref}/gmm_rf.json")
      set(_out "${CMAKE_CURRENT_BINARY_DIR}/regenerated/${_robot}")
      if(NOT PROXIMA_TEST_LONG_RUNS)  # a small problem through the same code (tests/CMakeLists.txt)
        add_test(NAME learning.learn_proxy_${_robot}_small
                 COMMAND learn_proxy --robot ${_robot} --out ${_out}_small --quiet --samples 2000 --kmax 6
                         --kl-samples 2000)
        set_tests_properties(learning.learn_proxy_${_robot}_small PROPERTIES TIMEOUT 900)
        continue()
      endif()
      add_test(NAME learning.learn_proxy_${_robot} COMMAND learn_proxy --robot ${_robot} --out ${_out} --quiet)
      set_tests_properties(learning.learn_proxy_${_robot} PROPERTIES FIXTURES_SETUP learned_${_robot} TIMEOUT 900)
      foreach(_file gmm_rf.json gmm_lf.json gmm_rh.json gmm_lh.json box_rf.json box_lf.json box_rh.json box_lh.json
                    hull_rf.json hull_lf.json hull_rh.json hull_lh.json kl.csv)
        add_test(NAME learning.${_robot}_${_file}_is_regenerated
                 COMMAND ${CMAKE_COMMAND} -E compare_files ${_out}/${_file} ${_ref}/${_file})
        set_tests_properties(learning.${_robot}_${_file}_is_regenerated PROPERTIES FIXTURES_REQUIRED learned_${_robot})
      endforeach()
    endif()
  endforeach()
  # Bad arguments are rejected with a message naming the argument.
  add_test(NAME learning.learn_proxy_rejects_unknown_robot COMMAND learn_proxy --robot atlas --out unused)
  set_tests_properties(learning.learn_proxy_rejects_unknown_robot PROPERTIES
                       PASS_REGULAR_EXPRESSION "--robot: atlas not in")
  add_test(NAME learning.learn_proxy_rejects_zero_samples COMMAND learn_proxy --robot hrp2 --samples 0 --out unused)
  set_tests_properties(learning.learn_proxy_rejects_zero_samples PROPERTIES
                       PASS_REGULAR_EXPRESSION "--samples: expected an integer >= 1, got '0'")
  add_test(NAME learning.learn_proxy_rejects_zero_kmax COMMAND learn_proxy --robot hrp2 --kmax 0 --out unused)
  set_tests_properties(learning.learn_proxy_rejects_zero_kmax PROPERTIES
                       PASS_REGULAR_EXPRESSION "--kmax: expected an integer in 1..75, got '0'")
  add_test(NAME learning.learn_proxy_rejects_kmax_above_75 COMMAND learn_proxy --robot hrp2 --kmax 76 --out unused)
  set_tests_properties(learning.learn_proxy_rejects_kmax_above_75 PROPERTIES
                       PASS_REGULAR_EXPRESSION "--kmax: expected an integer in 1..75, got '76'")
  add_test(NAME learning.learn_proxy_rejects_kmax_above_samples
           COMMAND learn_proxy --robot hrp2 --samples 5 --kmax 6 --out unused)
  set_tests_properties(learning.learn_proxy_rejects_kmax_above_samples PROPERTIES
                       PASS_REGULAR_EXPRESSION "--kmax 6 is larger than --samples 5")
  add_test(NAME learning.learn_proxy_rejects_bad_bandwidth
           COMMAND learn_proxy --robot hrp2 --bandwidth -1 --out unused)
  set_tests_properties(learning.learn_proxy_rejects_bad_bandwidth PROPERTIES
                       PASS_REGULAR_EXPRESSION "expected scott, silverman or a bandwidth > 0")
endif()
