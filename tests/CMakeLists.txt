find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# One binary for every test file: on 2 cores, linking one executable beats linking a dozen.
set(SIMPLAN_ALL_TEST_SOURCES
  test_util.cpp
  geometry_test.cpp
  robot_loader_test.cpp
  dynamics_test.cpp
  cli_test.cpp
  self_collision_test.cpp
  simulator_test.cpp
  oracle/urdf_for_mujoco.cpp
  mujoco_oracle_test.cpp
  mujoco_robot_test.cpp
  accuracy_test.cpp
  trajectory_test.cpp
  objective_test.cpp
  search_test.cpp
  nlp_test.cpp
  refine_test.cpp
  export_test.cpp
  robustness_test.cpp
  files_test.cpp
  init_robot_test.cpp
  experiment_test.cpp
  identify_test.cpp
  replay_test.cpp
  mpi_test.cpp
)
# A run that takes a few suites compiles only their files (scripts/test's ThreadSanitizer run):
# test_util.cpp and the files listed here, or every file when empty.
set(SIMPLAN_TEST_FILES "" CACHE STRING "test files to build (test_util.cpp always), ';'-separated; empty: all")
if(SIMPLAN_TEST_FILES)
  set(SIMPLAN_TEST_SOURCES test_util.cpp ${SIMPLAN_TEST_FILES})
else()
  set(SIMPLAN_TEST_SOURCES ${SIMPLAN_ALL_TEST_SOURCES})
endif()
add_executable(simplan_tests ${SIMPLAN_TEST_SOURCES})
# A unity build (CMAKE_UNITY_BUILD, scripts/test's sanitizer runs) leaves the tests as they are: each
# file keeps helpers of its own (a temporary folder, a robot path) in an anonymous namespace, and one
# translation unit of several files would see them twice.
set_target_properties(simplan_tests PROPERTIES UNITY_BUILD OFF)
target_include_directories(simplan_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(simplan_tests PRIVATE
  SIMPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SIMPLAN_BINARY="$<TARGET_FILE:simplan>")
target_link_libraries(simplan_tests PRIVATE simplan_core tinyxml2::tinyxml2 Qhull::qhull_r assimp::assimp
  mujoco::mujoco GTest::gtest_main)
add_dependencies(simplan_tests simplan)
# export_test.cpp reads PNGs (its own reader, on zlib).
target_link_libraries(simplan_tests PRIVATE ZLIB::ZLIB)
gtest_discover_tests(simplan_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The user-facing documents: links resolve, the README's commands run as written (small budgets),
# and bench/run_all still writes every table of docs/benchmarks.md.
add_test(NAME Docs.LinksResolve COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_links.sh ${CMAKE_SOURCE_DIR})
add_test(NAME Docs.ReadmeCommandsRun
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_commands.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
add_test(NAME Docs.BenchRunAllWritesEveryTable
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/bench_run_all.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(Docs.ReadmeCommandsRun Docs.BenchRunAllWritesEveryTable PROPERTIES TIMEOUT 900)
# problems/sim_to_real: every step of the loop feeds the next (tiny budgets).
add_test(NAME SimToReal.EveryStepFeedsTheNext
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/sim_to_real_loop.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(SimToReal.EveryStepFeedsTheNext PROPERTIES TIMEOUT 600)

# MPI across ranks.
if(SIMPLAN_WITH_MPI)
  target_compile_definitions(simplan_tests PRIVATE SIMPLAN_TESTS_WITH_MPI)
endif()
