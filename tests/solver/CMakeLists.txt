proxima_add_test(test_nlp test_nlp.cpp)
proxima_add_test(test_kkt test_kkt.cpp)
proxima_add_test(test_sqp test_sqp.cpp)
