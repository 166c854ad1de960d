cmake_minimum_required(VERSION 3.25)
project(vantage VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VANTAGE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VANTAGE_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(octomap REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
# The stereo hardware layer: calibration, rectification, block matching, image and video I/O.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio features2d video)
# NEWUOA for the next-best-view planner (paper 001). Debian ships two configs named NLopt (libnlopt-dev: the C
# library, target NLopt::nlopt; libnlopt-cxx-dev: nlopt.hpp and NLopt::nlopt_cxx). nlopt.hpp is a header-only
# wrapper over the C API, so either library serves; take whichever config was found.
find_package(NLopt 2.7 REQUIRED CONFIG)
if(TARGET NLopt::nlopt)
  set(VANTAGE_NLOPT NLopt::nlopt)
else()
  set(VANTAGE_NLOPT NLopt::nlopt_cxx)
endif()

set(VANTAGE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

# --- engine: world model, cameras, evaluator interface and backends, I/O ---
file(GLOB VANTAGE_ENGINE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/engine/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/engine/backends/*.cpp)
add_library(vantage_engine ${VANTAGE_ENGINE_SOURCES})
add_library(vantage::engine ALIAS vantage_engine)
target_include_directories(vantage_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(vantage_engine PRIVATE ${VANTAGE_WARNINGS})
# The grey render's noise texture must be identical on every machine: no fused multiply-add may change a rounding.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/engine/surface_texture.cpp PROPERTIES
                            COMPILE_OPTIONS -ffp-contract=off)
target_compile_definitions(vantage_engine PUBLIC VANTAGE_VERSION="${PROJECT_VERSION}")
# liboctomap's CMake config exports plain variables, not targets.
target_include_directories(vantage_engine SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(vantage_engine
  PUBLIC Eigen3::Eigen
  PRIVATE embree ${OCTOMAP_LIBRARIES} assimp::assimp yaml-cpp nlohmann_json::nlohmann_json
          TBB::tbb PNG::PNG Threads::Threads)

# --- EGL/OpenGL backends (issue 3): GL libraries and shaders embedded at build time ---
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
# GLM for the GL side's host types (uniforms, storage-block structs, vertices: engine/backends/gl_math.h), header-only.
find_package(glm CONFIG REQUIRED)
file(GLOB VANTAGE_SHADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl)
set(VANTAGE_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${VANTAGE_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/shaders -DOUTPUT=${VANTAGE_EMBEDDED_SHADERS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  DEPENDS ${VANTAGE_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  COMMENT "Embedding GLSL shaders")
target_sources(vantage_engine PRIVATE ${VANTAGE_EMBEDDED_SHADERS})
# GL 4.5 entry points come straight from libglvnd's libOpenGL (GL_GLEXT_PROTOTYPES), no loader library.
target_compile_definitions(vantage_engine PRIVATE GL_GLEXT_PROTOTYPES EGL_EGLEXT_PROTOTYPES)
target_link_libraries(vantage_engine PRIVATE OpenGL::OpenGL OpenGL::EGL glm::glm)
# --- end of EGL/OpenGL section ---

# --- robots: robot and stereo-head descriptions, head kinematics, stereo sources, map updates ---
file(GLOB VANTAGE_ROBOTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/robots/*.cpp)
add_library(vantage_robots ${VANTAGE_ROBOTS_SOURCES})
add_library(vantage::robots ALIAS vantage_robots)
target_compile_options(vantage_robots PRIVATE ${VANTAGE_WARNINGS})
target_link_libraries(vantage_robots PUBLIC vantage::engine ${OpenCV_LIBS} PRIVATE yaml-cpp TBB::tbb nlohmann_json::nlohmann_json)
target_include_directories(vantage_robots SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# --- planners: one folder each (visibility_map, nbv_modelling, mpc_exploration, active_classification) ---
file(GLOB VANTAGE_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/planners/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/planners/*/*.cpp)
add_library(vantage_planners ${VANTAGE_PLANNER_SOURCES})
add_library(vantage::planners ALIAS vantage_planners)
target_compile_options(vantage_planners PRIVATE ${VANTAGE_WARNINGS})
target_link_libraries(vantage_planners PUBLIC vantage::robots nlohmann_json::nlohmann_json
                      PRIVATE yaml-cpp TBB::tbb PNG::PNG ${VANTAGE_NLOPT})
# run.json records the revision the binary was built from, when the source is a git checkout.
execute_process(COMMAND git -C ${CMAKE_CURRENT_SOURCE_DIR} rev-parse --short HEAD OUTPUT_VARIABLE VANTAGE_GIT_REVISION
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/planners/run_record.cpp PROPERTIES
                            COMPILE_DEFINITIONS VANTAGE_GIT_REVISION="${VANTAGE_GIT_REVISION}")
target_include_directories(vantage_planners SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})

# --- the vantage command ---
file(GLOB VANTAGE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(vantage ${VANTAGE_CLI_SOURCES})
target_compile_options(vantage PRIVATE ${VANTAGE_WARNINGS})
# `vantage score --mpi` (Open MPI); MPI is initialised only when that flag is given.
# Only MPI's C API is used (from C++); the deprecated C++ bindings are not needed.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
target_link_libraries(vantage PRIVATE vantage::planners vantage::engine CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb
                      MPI::MPI_CXX)
# Default inputs (the built-in search room) are found in the source tree.
target_compile_definitions(vantage PRIVATE VANTAGE_ASSETS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets")

if(VANTAGE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB VANTAGE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
  add_executable(vantage_tests ${VANTAGE_TEST_SOURCES})
  target_compile_options(vantage_tests PRIVATE ${VANTAGE_WARNINGS})
  target_include_directories(vantage_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(vantage_tests PRIVATE vantage::planners vantage::engine GTest::gtest_main ${OCTOMAP_LIBRARIES}
                        OpenGL::OpenGL OpenGL::EGL
                        nlohmann_json::nlohmann_json TBB::tbb)
  target_compile_definitions(vantage_tests PRIVATE
    VANTAGE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    VANTAGE_CLI_PATH="$<TARGET_FILE:vantage>")
  add_dependencies(vantage_tests vantage)
  include(GoogleTest)
  gtest_discover_tests(vantage_tests DISCOVERY_TIMEOUT 60)
  # bench/aggregate_runs.py (per-configuration statistics over run.json files) has a plain unittest; its plot
  # check skips itself when this interpreter has no matplotlib.
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME aggregate_runs
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/aggregate_runs_test.py)
  endif()
endif()

# --- benchmarks (issue 4): micro-benchmarks and peer baselines; keep bench edits inside this section ---
if(VANTAGE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB VANTAGE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(VANTAGE_BENCH_SOURCES)
    add_executable(vantage_microbench ${VANTAGE_BENCH_SOURCES})
    target_link_libraries(vantage_microbench PRIVATE vantage::engine benchmark::benchmark)
    target_compile_definitions(vantage_microbench PRIVATE VANTAGE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  # Peer baselines (OctoMap castRay, Open3D RaycastingScene) in their own executable, so that neither `vantage`
  # nor the tests depend on Open3D. Without libopen3d-dev the peers are not built and run_all.sh says so.
  find_package(Open3D QUIET)
  if(Open3D_FOUND)
    add_executable(vantage_bench_peers ${CMAKE_CURRENT_SOURCE_DIR}/bench/peers/peers_main.cpp
                   ${CMAKE_CURRENT_SOURCE_DIR}/bench/peers/octomap_peer.cpp
                   ${CMAKE_CURRENT_SOURCE_DIR}/bench/peers/open3d_peer.cpp)
    target_compile_options(vantage_bench_peers PRIVATE ${VANTAGE_WARNINGS})
    target_include_directories(vantage_bench_peers SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
    target_link_libraries(vantage_bench_peers PRIVATE vantage::engine Open3D::Open3D ${OCTOMAP_LIBRARIES}
                          CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
    target_compile_definitions(vantage_bench_peers PRIVATE VANTAGE_ASSETS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets")
  else()
    message(STATUS "Open3D not found: vantage_bench_peers (OctoMap and Open3D baselines) is not built")
  endif()
endif()
# The OctoMap peer is checked against the reference backend by the test suite (tests/bench_peers_test.cpp).
if(VANTAGE_BUILD_TESTS)
  target_sources(vantage_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench/peers/octomap_peer.cpp)
endif()
