proxima_add_test(test_sqp test_sqp.cpp)
