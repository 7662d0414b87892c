cmake_minimum_required(VERSION 3.22)
project(simplan VERSION 0.1.0 LANGUAGES CXX)

# Every dependency is installed by scripts/setup; this file only finds them.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# address: AddressSanitizer and UndefinedBehaviorSanitizer (ON means the same); thread: ThreadSanitizer.
set(SIMPLAN_SANITIZE "OFF" CACHE STRING "OFF, address (AddressSanitizer + UndefinedBehaviorSanitizer) or thread")
option(SIMPLAN_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz)" OFF)
option(SIMPLAN_BUILD_TESTS "Build the tests" ON)
option(SIMPLAN_BUILD_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra)

# AVX2 and FMA (x86-64-v3) when the building machine has them: simplan is built where it runs (the
# setup and test scripts build from source), and they take about 8% off a simulation step.
set(SIMPLAN_ARCH "auto" CACHE STRING "auto (x86-64-v3 when this CPU has AVX2 and FMA), native, or none")
if(SIMPLAN_ARCH STREQUAL "auto")
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=x86-64-v3 SIMPLAN_HAS_V3_FLAG)
  set(_cpu "")
  if(EXISTS /proc/cpuinfo)
    file(READ /proc/cpuinfo _cpu LIMIT 20000)
  endif()
  if(SIMPLAN_HAS_V3_FLAG AND _cpu MATCHES " avx2 " AND _cpu MATCHES " fma " AND _cpu MATCHES " bmi2 ")
    add_compile_options(-march=x86-64-v3)
    message(STATUS "simplan: building for x86-64-v3 (AVX2, FMA)")
  endif()
elseif(SIMPLAN_ARCH STREQUAL "native")
  add_compile_options(-march=native)
endif()
if(SIMPLAN_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(SIMPLAN_SANITIZE STREQUAL "address" OR SIMPLAN_SANITIZE STREQUAL "ON")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(NOT SIMPLAN_SANITIZE MATCHES "^(OFF|off|)$")
  message(FATAL_ERROR "SIMPLAN_SANITIZE=${SIMPLAN_SANITIZE}: expected OFF, address or thread")
endif()
if(SIMPLAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SIMPLAN_FUZZ needs clang (libFuzzer): configure with CXX=clang++ (scripts/fuzz does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(urdfdom REQUIRED CONFIG)
find_package(tinyxml2 REQUIRED CONFIG)
find_package(yaml-cpp 0.7 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(Qhull REQUIRED CONFIG)
find_package(assimp REQUIRED CONFIG)
find_package(mujoco REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(ccd REQUIRED CONFIG)
# Two NLopt configs share the name; the C++ one is in nlopt_cxx (../shared/docs/dependencies.md).
find_package(NLopt REQUIRED CONFIG HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)
find_package(Threads REQUIRED)
# Ipopt 3.11 has only a pkg-config file; it also adds the -DHAVE_CSTDDEF that IpSmartPtr.hpp needs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense)

add_library(simplan_core STATIC
  src/config/yaml_reader.cpp
  src/config/csv_reader.cpp
  src/model/model.cpp
  src/model/robot_loader.cpp
  src/model/overlay.cpp
  src/model/mesh_io.cpp
  src/model/convex_hull.cpp
  src/model/primitive_sampling.cpp
  src/model/farthest_point.cpp
  src/init_robot/guess.cpp
  src/dynamics/kinematics.cpp
  src/dynamics/aba.cpp
  src/dynamics/lanes.cpp
  src/dynamics/rnea.cpp
  src/dynamics/crba.cpp
  src/dynamics/energy.cpp
  src/contact/self_collision.cpp
  src/mujoco/mujoco_robot.cpp
  src/mujoco/mujoco_record.cpp
  src/simulator/simulator.cpp
  src/simulator/recording.cpp
  src/simulator/accuracy.cpp
  src/simulator/settle.cpp
  src/trajectory/trajectory.cpp
  src/config/problem.cpp
  src/config/environment.cpp
  src/config/robustness.cpp
  src/robust/scenarios.cpp
  src/robust/report.cpp
  src/objective/objective.cpp
  src/objective/robust_objective.cpp
  src/parallel/thread_pool.cpp
  src/planner/planner.cpp
  src/planner/refine.cpp
  solvers/search.cpp
  solvers/paper_ea.cpp
  solvers/cmaes.cpp
  solvers/ipopt_nlp.cpp
)
target_include_directories(simplan_core PUBLIC include PRIVATE src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(simplan_core PRIVATE SIMPLAN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(simplan_core
  PUBLIC Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model NLopt::nlopt_cxx PkgConfig::IPOPT nlohmann_json::nlohmann_json Threads::Threads tinyxml2::tinyxml2 yaml-cpp Qhull::qhull_r assimp::assimp mujoco::mujoco ccd
          SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)

# MATLAB export and pictures of a run (simplan export / render; matlab_export/). The viewer page is
# compiled in from src/render/viewer.html.
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(ZLIB REQUIRED)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/src/render/viewer.html SIMPLAN_VIEWER_HTML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS src/render/viewer.html src/render/viewer_html.cpp.in)
configure_file(src/render/viewer_html.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_html.cpp @ONLY)
target_sources(simplan_core PRIVATE
  matlab_export/mat_writer.cpp
  src/render/run_folder.cpp
  src/render/png.cpp
  src/render/raster.cpp
  src/render/render.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_html.cpp
)
target_link_libraries(simplan_core PRIVATE PkgConfig::MATIO ZLIB::ZLIB)

add_executable(simplan
  src/cli/main.cpp
  src/cli/robot_args.cpp
  src/cli/cmd_info.cpp
  src/cli/cmd_fd.cpp
  src/cli/cmd_sim.cpp
  src/cli/cmd_bench.cpp
  src/cli/cmd_bench_accuracy.cpp
  src/cli/cmd_bench_vertices.cpp
  src/cli/cmd_init_robot.cpp
  src/cli/cmd_plan.cpp
  src/cli/cmd_settle.cpp
  src/cli/cmd_bench_search.cpp
  src/cli/cmd_bench_rollouts.cpp
  src/cli/cmd_refine.cpp
  src/cli/cmd_bench_refine.cpp
  src/cli/cmd_bench_report.cpp
  src/cli/cmd_export.cpp
  src/cli/cmd_render.cpp
  src/cli/octave.cpp
)
target_include_directories(simplan PRIVATE src)
target_compile_definitions(simplan PRIVATE SIMPLAN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# simplan replay: a run's motion in MuJoCo against simplan's own rollout.
target_sources(simplan_core PRIVATE src/replay/replay.cpp)
target_sources(simplan PRIVATE src/cli/cmd_replay.cpp src/cli/cmd_robustness.cpp src/cli/run_result.cpp)

# MPI across ranks (plan, bench rollouts; include/simplan/mpi_evaluator.hpp). Optional: without it
# the same binary runs as one process. Every MPI call is in one file, a library of its own, so that
# MPI's flags reach no other file. Only the simplan binary links MPI, and MPI's libraries come before
# Ipopt's on its link line: the sequential MUMPS under Ipopt exports dummy MPI_Init, MPI_Comm_rank
# and MPI_Finalize, and the first library among the binary's DT_NEEDED provides them
# (../shared/docs/dependencies.md). With them from MUMPS every rank believes it is rank 0.
# The C bindings: Open MPI's C++ ones are deprecated (removed from MPI-3) and need libmpi_cxx.
# FindMPI checks them with the C compiler.
enable_language(C)
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  set(SIMPLAN_MPI_DEFAULT ON)
else()
  set(SIMPLAN_MPI_DEFAULT OFF)
endif()
option(SIMPLAN_WITH_MPI "Evaluate generations across MPI ranks (mpirun -np K simplan plan ...)" ${SIMPLAN_MPI_DEFAULT})
add_library(simplan_mpi STATIC src/parallel/mpi_evaluator.cpp)
target_include_directories(simplan_mpi PUBLIC include)
target_link_libraries(simplan_mpi PUBLIC Eigen3::Eigen)
if(SIMPLAN_WITH_MPI)
  if(NOT MPI_C_FOUND)
    message(FATAL_ERROR "SIMPLAN_WITH_MPI is ON but no MPI was found (scripts/setup installs libopenmpi-dev)")
  endif()
  target_compile_definitions(simplan_mpi PRIVATE SIMPLAN_WITH_MPI)
  target_link_libraries(simplan_mpi PRIVATE MPI::MPI_C)
  # Right after simplan_mpi, which is the first to need them: GCC here links with --as-needed, so
  # libraries named before any reference to them are dropped from that place on the line.
  target_link_libraries(simplan PRIVATE simplan_mpi ${MPI_C_LIBRARIES})
  message(STATUS "simplan: MPI ${MPI_C_VERSION} (mpirun: ${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "simplan: without MPI")
endif()
target_link_libraries(simplan PRIVATE simplan_mpi)

target_link_libraries(simplan PRIVATE simplan_core CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(simplan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Model identification (issue 6): Ceres 2.1 (static libceres.a, glog) for the fit.
find_package(Ceres 2.1 REQUIRED CONFIG)
target_sources(simplan_core PRIVATE
  src/identify/log.cpp
  src/identify/parameters.cpp
  src/identify/record.cpp
  src/identify/std_check.cpp
  src/identify/experiment.cpp
  solvers/ceres_identify.cpp
)
target_link_libraries(simplan_core PRIVATE Ceres::ceres)
target_sources(simplan PRIVATE src/cli/cmd_record.cpp src/cli/cmd_identify.cpp src/cli/cmd_bench_identify.cpp
                               src/cli/cmd_experiment.cpp src/cli/cmd_apply_params.cpp)

if(SIMPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SIMPLAN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SIMPLAN_FUZZ)
  foreach(target problem overlay urdf stl obj csv log identify checkpoint)
    add_executable(fuzz_${target} tests/fuzz/fuzz_readers.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE SIMPLAN_FUZZ_TARGET="${target}" SIMPLAN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    target_include_directories(fuzz_${target} PRIVATE src)
    target_link_libraries(fuzz_${target} PRIVATE simplan_core nlohmann_json::nlohmann_json)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
