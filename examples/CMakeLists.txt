# Examples and tools. Binaries land in build/examples/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
find_package(CLI11 CONFIG REQUIRED)

function(proxima_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE proxima::proxima proxima_warnings CLI11::CLI11)
  target_compile_definitions(${name} PRIVATE PROXIMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             PROXIMA_ROBOTS_DIR="${PROXIMA_ROBOTS_DIR}")
endfunction()
