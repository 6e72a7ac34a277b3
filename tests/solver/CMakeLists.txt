proxima_add_test(test_nlp test_nlp.cpp)
proxima_add_test(test_kkt test_kkt.cpp)
proxima_add_test(test_sqp test_sqp.cpp)
proxima_add_test(test_sqp_regressions test_sqp_regressions.cpp)
# The no-malloc test hooks SuiteSparse's allocator (SuiteSparse_config), defined in libsuitesparseconfig.
find_library(PROXIMA_SUITESPARSECONFIG_LIBRARY NAMES suitesparseconfig)
if(PROXIMA_SUITESPARSECONFIG_LIBRARY)
  proxima_add_test(test_sqp_no_malloc test_sqp_no_malloc.cpp LIBS ${PROXIMA_SUITESPARSECONFIG_LIBRARY})
else()
  message(WARNING "libsuitesparseconfig not found: test_sqp_no_malloc is not built")
endif()
if(TARGET proxima::ipopt)
  proxima_add_test(test_ipopt_adapter test_ipopt_adapter.cpp LIBS proxima::ipopt)
endif()
# The example of docs/solver.md#api runs: its derivative check passes and it reaches HS71's published
# optimum (its exit code says both).
if(TARGET solve_hs71)
  add_test(NAME examples.solve_hs71 COMMAND solve_hs71 --quiet)
endif()
