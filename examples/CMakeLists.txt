# Examples and tools. Binaries land in build/examples/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
find_package(CLI11 CONFIG REQUIRED)

function(proxima_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE proxima::proxima proxima_warnings proxima_native CLI11::CLI11)
  target_compile_definitions(${name} PRIVATE PROXIMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             PROXIMA_ROBOTS_DIR="${PROXIMA_ROBOTS_DIR}")
endfunction()

# --- urdf2hpp: robot headers from URDF + SRDF ------------------------------------------------------
find_package(tinyxml2 CONFIG QUIET)
if(TARGET tinyxml2::tinyxml2)
  proxima_add_example(urdf2hpp urdf2hpp/urdf2hpp.cpp)
  target_link_libraries(urdf2hpp PRIVATE tinyxml2::tinyxml2)
  include(urdf2hpp/robots.cmake)
  # Rewrites include/proxima/robots/{talos,hrp2}.hpp from the robot data folder.
  add_custom_target(regenerate_robots
    COMMAND urdf2hpp --data-root ${PROXIMA_ROBOTS_DIR} ${PROXIMA_TALOS_URDF2HPP_ARGS}
            --out ${PROJECT_SOURCE_DIR}/include/proxima/robots/talos.hpp
    COMMAND urdf2hpp --data-root ${PROXIMA_ROBOTS_DIR} ${PROXIMA_HRP2_URDF2HPP_ARGS}
            --out ${PROJECT_SOURCE_DIR}/include/proxima/robots/hrp2.hpp
    COMMENT "Regenerating the robot headers from ${PROXIMA_ROBOTS_DIR}" VERBATIM)
else()
  message(WARNING "tinyxml2 not found: urdf2hpp is not built (apt-get install libtinyxml2-dev)")
endif()

proxima_add_example(kinematics_demo kinematics_demo.cpp)
