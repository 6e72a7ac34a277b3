# One executable (a unity build: the solver is compiled once), with the IPOPT cross-checks when IPOPT is
# found. The no-malloc test stays apart: it replaces the global operator new.
set(_solver_tests test_nlp.cpp test_kkt.cpp test_sqp.cpp test_sqp_regressions.cpp)
set(_solver_libs "")
if(TARGET proxima::ipopt)
  list(APPEND _solver_tests test_ipopt_adapter.cpp)
  list(APPEND _solver_libs proxima::ipopt)
endif()
proxima_add_test(test_solver ${_solver_tests} LIBS ${_solver_libs})
# The no-malloc test hooks SuiteSparse's allocator (SuiteSparse_config), defined in libsuitesparseconfig.
find_library(PROXIMA_SUITESPARSECONFIG_LIBRARY NAMES suitesparseconfig)
if(PROXIMA_SUITESPARSECONFIG_LIBRARY)
  proxima_add_test(test_sqp_no_malloc test_sqp_no_malloc.cpp LIBS ${PROXIMA_SUITESPARSECONFIG_LIBRARY})
else()
  message(WARNING "libsuitesparseconfig not found: test_sqp_no_malloc is not built")
endif()
# The example of docs/solver.md#api runs: its derivative check passes and it reaches HS71's published
# optimum (its exit code says both).
if(TARGET solve_hs71)
  add_test(NAME examples.solve_hs71 COMMAND solve_hs71 --quiet)
endif()
