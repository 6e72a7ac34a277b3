proxima_add_test(test_dynamics test_dynamics.cpp)
proxima_add_test(test_rk4 test_rk4.cpp)
