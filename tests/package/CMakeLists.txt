# Package tests: a consumer built against the installed package (find_package) and one through
# add_subdirectory, each configured, built and run by ctest.
set(_prefix "${CMAKE_BINARY_DIR}/package-test-prefix")
add_test(NAME package.install
         COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${_prefix})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP proxima_installed)

add_test(NAME package.find_package
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/find_package
                 ${CMAKE_CURRENT_BINARY_DIR}/find_package --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCMAKE_PREFIX_PATH=${_prefix} -DCMAKE_BUILD_TYPE=Release
                 --test-command consumer)
set_tests_properties(package.find_package PROPERTIES FIXTURES_REQUIRED proxima_installed TIMEOUT 600)

add_test(NAME package.add_subdirectory
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/add_subdirectory
                 ${CMAKE_CURRENT_BINARY_DIR}/add_subdirectory --build-generator ${CMAKE_GENERATOR}
                 --build-options -DPROXIMA_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release
                 --test-command consumer)
set_tests_properties(package.add_subdirectory PROPERTIES TIMEOUT 600)
