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
# The libraries (engine, robots, planners) are shared unless -DBUILD_SHARED_LIBS=OFF: what `cmake --install` puts
# under lib/ for other projects (find_package(Vantage), see the install section at the end).
option(BUILD_SHARED_LIBS "Build the vantage libraries as shared libraries" ON)
include(GNUInstallDirs)
# Installed programs and libraries find the libraries beside them (lib/ of the same prefix), wherever it is moved.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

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

# Sanitized builds (issue 19), set before any target so that every one of ours is instrumented (the Debian
# libraries are not). VANTAGE_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer, any undefined behaviour
# fatal; the test executable then holds the fast suites below (readers, command line, counting core), since a
# sanitized build of everything does not fit in CI beside the Release build. VANTAGE_BUILD_FUZZERS (clang, implies
# VANTAGE_SANITIZE): the fuzz targets of tests/fuzz, with libFuzzer's coverage instrumentation in the readers they
# drive. scripts/sanitize.sh builds and runs both. VANTAGE_SANITIZERS narrows the list, e.g. to `undefined` for the
# long fuzz campaigns of bench/fuzz.sh, where AddressSanitizer's allocator made the YAML readers 3 to 10 times slower.
option(VANTAGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (fast test suites only)" OFF)
option(VANTAGE_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang; implies VANTAGE_SANITIZE)" OFF)
if(VANTAGE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VANTAGE_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(VANTAGE_SANITIZE ON)
endif()
set(VANTAGE_SANITIZERS "address,undefined" CACHE STRING "The -fsanitize= list of VANTAGE_SANITIZE")
if(VANTAGE_SANITIZE)
  add_compile_options(-fsanitize=${VANTAGE_SANITIZERS} -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${VANTAGE_SANITIZERS})
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_compile_options(-gline-tables-only)  # file:line in the sanitizers' reports, at little build cost
  endif()
endif()

# --- engine: world model, cameras, evaluator interface and backends, I/O ---
file(GLOB VANTAGE_ENGINE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/engine/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/engine/backends/*.cpp)
add_library(vantage_engine ${VANTAGE_ENGINE_SOURCES})
add_library(Vantage::engine ALIAS vantage_engine)
# Headers are included as "engine/world.h", "robots/...", "planners/...": from the source root here, from
# include/vantage/ once installed (include/ for the umbrella <vantage/vantage.h>).
target_include_directories(vantage_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/vantage> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(vantage_engine PRIVATE ${VANTAGE_WARNINGS})
# The grey render's noise texture must be identical on every machine: no fused multiply-add may change a rounding.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/engine/surface_texture.cpp PROPERTIES
                            COMPILE_OPTIONS -ffp-contract=off)
target_compile_definitions(vantage_engine PUBLIC VANTAGE_VERSION="${PROJECT_VERSION}")
# liboctomap's imported targets carry no include directories.
target_include_directories(vantage_engine SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
# OpenCV draws the pictures (engine/figure.h, whose header includes its core and imgproc).
target_include_directories(vantage_engine SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vantage_engine
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE embree octomap octomath assimp::assimp yaml-cpp nlohmann_json::nlohmann_json
          TBB::tbb PNG::PNG Threads::Threads ${CMAKE_DL_LIBS})
# The shipped data (assets/: scenes, cameras, poses, parameter defaults) is found beside the library at run time
# (engine/assets.h): share/vantage/assets once installed, this link in the build tree.
# Installed, the assets are this far from the libraries and from the programs (lib/x86_64-linux-gnu/ under /usr, for
# one), wherever the prefix is then moved.
file(RELATIVE_PATH VANTAGE_LIB_TO_ASSETS ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR}/vantage/assets)
file(RELATIVE_PATH VANTAGE_BIN_TO_ASSETS ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/vantage/assets)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/engine/assets.cpp PROPERTIES COMPILE_DEFINITIONS
  "VANTAGE_LIB_TO_ASSETS=\"${VANTAGE_LIB_TO_ASSETS}\";VANTAGE_BIN_TO_ASSETS=\"${VANTAGE_BIN_TO_ASSETS}\"")
if(NOT CMAKE_CURRENT_BINARY_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)  # in the source tree, assets/ is beside it
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/assets ${CMAKE_CURRENT_BINARY_DIR}/assets SYMBOLIC)
endif()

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
add_library(Vantage::robots ALIAS vantage_robots)
target_compile_options(vantage_robots PRIVATE ${VANTAGE_WARNINGS})
target_link_libraries(vantage_robots PUBLIC Vantage::engine ${OpenCV_LIBS} PRIVATE yaml-cpp TBB::tbb nlohmann_json::nlohmann_json)

# --- planners: one folder each (visibility_map, nbv_modelling, mpc_exploration, active_classification) ---
file(GLOB VANTAGE_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/planners/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/planners/*/*.cpp)
add_library(vantage_planners ${VANTAGE_PLANNER_SOURCES})
add_library(Vantage::planners ALIAS vantage_planners)
target_compile_options(vantage_planners PRIVATE ${VANTAGE_WARNINGS})
# Open3D (libopen3d-dev) computes the Fast Point Feature Histograms of the active classification's detector
# (paper 004); it stays private to the planners, no header of ours includes it.
find_package(Open3D REQUIRED)
target_link_libraries(vantage_planners PUBLIC Vantage::robots nlohmann_json::nlohmann_json
                      PRIVATE yaml-cpp TBB::tbb PNG::PNG ${VANTAGE_NLOPT} Open3D::Open3D)
# run.json records the revision the binary was built from (with -dirty for uncommitted changes), when the source is
# a git checkout: looked up at every build, not once at configure time, so that it follows later commits.
add_custom_target(vantage_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/git_revision.h -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/git_revision.h
  VERBATIM)
add_dependencies(vantage_planners vantage_git_revision)
target_include_directories(vantage_planners PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_include_directories(vantage_planners SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})

# --- the vantage command ---
file(GLOB VANTAGE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
# The subcommands that need the engine alone, compiled once for `vantage` and for vantage_engine_bench.
set(VANTAGE_CLI_ENGINE_SOURCES)
foreach(source run_app common progress info_command bench_command)
  list(APPEND VANTAGE_CLI_ENGINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/${source}.cpp)
endforeach()
list(REMOVE_ITEM VANTAGE_CLI_SOURCES ${VANTAGE_CLI_ENGINE_SOURCES})
add_library(vantage_cli_engine OBJECT ${VANTAGE_CLI_ENGINE_SOURCES})
target_compile_options(vantage_cli_engine PRIVATE ${VANTAGE_WARNINGS})
target_link_libraries(vantage_cli_engine PUBLIC Vantage::engine CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
add_executable(vantage ${VANTAGE_CLI_SOURCES})
target_compile_options(vantage PRIVATE ${VANTAGE_WARNINGS})
# `vantage score --mpi` (Open MPI); MPI is initialised only when that flag is given.
# Only MPI's C API is used (from C++); the deprecated C++ bindings are not needed.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
target_link_libraries(vantage PRIVATE vantage_cli_engine Vantage::planners Vantage::engine CLI11::CLI11
                      nlohmann_json::nlohmann_json TBB::tbb MPI::MPI_CXX)
# `vantage info` and `vantage bench` on the engine alone, for machines that have a GPU but not our packages
# (bench/gpu_bundle.sh packs it with its shared libraries). Here rather than in the benchmarks' section: it is built
# from the command's sources, always (it needs no google-benchmark), and the Cli tests run it.
add_executable(vantage_engine_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/gpu/engine_bench_main.cpp)
target_compile_options(vantage_engine_bench PRIVATE ${VANTAGE_WARNINGS})
target_link_libraries(vantage_engine_bench PRIVATE vantage_cli_engine)

# --- Python (issue 16): the module `vantage` (pybind11 + numpy), built into build/python/ ---
# Over the shared engine (a static one would need position-independent objects, and would look for the assets
# from the module's folder); -DVANTAGE_BUILD_PYTHON=OFF builds without pybind11.
option(VANTAGE_BUILD_PYTHON "Build the Python module vantage (pybind11; needs BUILD_SHARED_LIBS)" ON)
if(VANTAGE_BUILD_PYTHON AND NOT BUILD_SHARED_LIBS)
  message(STATUS "BUILD_SHARED_LIBS is OFF: the Python module is not built")
endif()
if(VANTAGE_BUILD_PYTHON AND BUILD_SHARED_LIBS AND NOT VANTAGE_SANITIZE)
  # Debian's numpy and pytest are installed for the system interpreter: prefer it to another python3 on the PATH.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(vantage_python ${CMAKE_CURRENT_SOURCE_DIR}/python/vantage_module.cpp
                      ${CMAKE_CURRENT_SOURCE_DIR}/python/episodes.cpp)
  set_target_properties(vantage_python PROPERTIES OUTPUT_NAME vantage
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python)
  target_compile_options(vantage_python PRIVATE ${VANTAGE_WARNINGS})
  target_link_libraries(vantage_python PRIVATE Vantage::engine Vantage::planners)
  # Installed in lib/python3/dist-packages/ of the prefix (PYTHONPATH), finding the libraries from there.
  file(RELATIVE_PATH VANTAGE_MODULE_TO_LIBS ${CMAKE_INSTALL_PREFIX}/lib/python3/dist-packages ${CMAKE_INSTALL_FULL_LIBDIR})
  set_target_properties(vantage_python PROPERTIES INSTALL_RPATH "$ORIGIN/${VANTAGE_MODULE_TO_LIBS}")
  install(TARGETS vantage_python LIBRARY DESTINATION lib/python3/dist-packages)
endif()

# The readers that live outside the engine (robot descriptions, planner parameter files), for the sanitized
# suites and the fuzz targets, which need them without the rest of robots/ and planners/ (a robot description
# validates its stereo matching parameters with stereo_matching.cpp).
if(VANTAGE_SANITIZE)
  add_library(vantage_readers ${CMAKE_CURRENT_SOURCE_DIR}/robots/robot_description.cpp
              ${CMAKE_CURRENT_SOURCE_DIR}/robots/stereo_matching.cpp
              ${CMAKE_CURRENT_SOURCE_DIR}/planners/parameters.cpp
              ${CMAKE_CURRENT_SOURCE_DIR}/planners/visibility_map/search_parameters.cpp
              ${CMAKE_CURRENT_SOURCE_DIR}/planners/nbv_modelling/modelling_parameters.cpp
              ${CMAKE_CURRENT_SOURCE_DIR}/planners/mpc_exploration/exploration_parameters.cpp)
  target_link_libraries(vantage_readers PUBLIC Vantage::engine ${OpenCV_LIBS} nlohmann_json::nlohmann_json
                        PRIVATE yaml-cpp)
  target_include_directories(vantage_readers SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
endif()

if(VANTAGE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB VANTAGE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
  if(VANTAGE_SANITIZE)
    # The sanitizer job's suites (scripts/sanitize.sh builds only these and the fuzz targets, not the planners
    # or the command, to fit in CI): every reader and its error paths, the world model, and the counting core on
    # every backend, against vantage_readers for the readers outside the engine.
    set(VANTAGE_TEST_SOURCES)
    foreach(suite io octomap_io scene camera parameters world memory_budget face_mesh backend_conformance volumetric_oracle
                  occlusion_bounds)
      list(APPEND VANTAGE_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/tests/${suite}_test.cpp)
    endforeach()
  endif()
  add_executable(vantage_tests ${VANTAGE_TEST_SOURCES})
  target_compile_options(vantage_tests PRIVATE ${VANTAGE_WARNINGS})
  target_include_directories(vantage_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(vantage_tests PRIVATE Vantage::engine GTest::gtest_main ${OCTOMAP_LIBRARIES}
                        OpenGL::OpenGL OpenGL::EGL
                        nlohmann_json::nlohmann_json TBB::tbb yaml-cpp PNG::PNG)
  target_compile_definitions(vantage_tests PRIVATE
    VANTAGE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    VANTAGE_CLI_PATH="$<TARGET_FILE:vantage>")
  if(VANTAGE_SANITIZE)
    target_link_libraries(vantage_tests PRIVATE vantage_readers)
  else()
    target_link_libraries(vantage_tests PRIVATE Vantage::planners)
    add_dependencies(vantage_tests vantage vantage_engine_bench)  # the Cli tests run both
  endif()
  include(GoogleTest)
  # A test that hangs fails after 10 minutes (the longest takes some 20 s here).
  gtest_discover_tests(vantage_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  # bench/aggregate_runs.py (per-configuration statistics over run.json files) has a plain unittest; its plot
  # check skips itself when this interpreter has no matplotlib.
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME aggregate_runs
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/aggregate_runs_test.py)
  endif()
  # The Python module's pytest suite, against the module of this build.
  if(TARGET vantage_python)
    # No cache or bytecode written into the source tree.
    add_test(NAME python_module COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                        ${CMAKE_CURRENT_SOURCE_DIR}/tests/python)
    set_tests_properties(python_module PROPERTIES ENVIRONMENT
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;VANTAGE_CLI=$<TARGET_FILE:vantage>;VANTAGE_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  # `cmake --install` into a scratch prefix, examples/consumer built against it, the prefix moved (issue 16).
  if(NOT VANTAGE_SANITIZE)
    add_test(NAME install_and_consume
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
endif()

# --- benchmarks (issue 4): micro-benchmarks and peer baselines; keep bench edits inside this section ---
if(VANTAGE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB VANTAGE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(VANTAGE_BENCH_SOURCES)
    add_executable(vantage_microbench ${VANTAGE_BENCH_SOURCES})
    target_link_libraries(vantage_microbench PRIVATE Vantage::engine benchmark::benchmark)
    target_compile_definitions(vantage_microbench PRIVATE VANTAGE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  # Peer baselines (OctoMap castRay, Open3D RaycastingScene) in their own executable, apart from `vantage`.
  find_package(Open3D QUIET)
  if(Open3D_FOUND)
    add_executable(vantage_bench_peers ${CMAKE_CURRENT_SOURCE_DIR}/bench/peers/peers_main.cpp
                   ${CMAKE_CURRENT_SOURCE_DIR}/bench/peers/octomap_peer.cpp
                   ${CMAKE_CURRENT_SOURCE_DIR}/bench/peers/open3d_peer.cpp)
    target_compile_options(vantage_bench_peers PRIVATE ${VANTAGE_WARNINGS})
    target_include_directories(vantage_bench_peers SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
    target_link_libraries(vantage_bench_peers PRIVATE Vantage::engine Open3D::Open3D ${OCTOMAP_LIBRARIES}
                          CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
  else()
    message(STATUS "Open3D not found: vantage_bench_peers (OctoMap and Open3D baselines) is not built")
  endif()
endif()
# --- fuzz targets (issue 19): one per reader, each an executable of libFuzzer; bench/fuzz.sh runs them ---
if(VANTAGE_BUILD_FUZZERS)
  # Coverage feedback from the readers and what they build (the world), where the fuzzer's mutations matter; the
  # rest of the engine runs uninstrumented, which keeps the build short enough for CI.
  set(VANTAGE_READER_SOURCES)
  foreach(source engine/error engine/input_file engine/yaml_fields engine/octomap_io engine/scene engine/world
                 engine/world_io engine/camera engine/camera_io engine/pose_io engine/memory_budget
                 robots/robot_description planners/parameters planners/visibility_map/search_parameters
                 planners/nbv_modelling/modelling_parameters planners/mpc_exploration/exploration_parameters)
    list(APPEND VANTAGE_READER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${source}.cpp)
  endforeach()
  set_property(SOURCE ${VANTAGE_READER_SOURCES} APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  file(GLOB VANTAGE_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/fuzz_*.cpp)
  foreach(source ${VANTAGE_FUZZ_TARGETS})
    get_filename_component(target ${source} NAME_WE)
    add_executable(${target} ${source})
    target_compile_options(${target} PRIVATE ${VANTAGE_WARNINGS})
    target_link_libraries(${target} PRIVATE vantage_readers Vantage::engine)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    list(APPEND VANTAGE_FUZZ_TARGET_NAMES ${target})
  endforeach()
  # Seed inputs no asset provides (small OctoMap files of both formats), written by save_octomap.
  add_executable(vantage_fuzz_seeds ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/make_seeds.cpp)
  target_link_libraries(vantage_fuzz_seeds PRIVATE Vantage::engine)
  add_custom_target(vantage_fuzzers DEPENDS ${VANTAGE_FUZZ_TARGET_NAMES} vantage_fuzz_seeds)
endif()

# The OctoMap peer is checked against the reference backend by the test suite (tests/bench_peers_test.cpp).
if(VANTAGE_BUILD_TESTS AND NOT VANTAGE_SANITIZE)
  target_sources(vantage_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench/peers/octomap_peer.cpp)
endif()

# --- install (issue 16): libraries, public headers, the command, the shipped data, and a CMake package ---
# find_package(Vantage CONFIG REQUIRED) then gives Vantage::engine, Vantage::robots and Vantage::planners, their
# dependencies found by VantageConfig.cmake. Private headers stay out: the backends' internals and the YAML
# helpers (which would need yaml-cpp's headers); no public header includes them.
set_target_properties(vantage_engine PROPERTIES EXPORT_NAME engine VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
set_target_properties(vantage_robots PROPERTIES EXPORT_NAME robots VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
set_target_properties(vantage_planners PROPERTIES EXPORT_NAME planners VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
install(TARGETS vantage_engine vantage_robots vantage_planners EXPORT VantageTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS vantage RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES include/vantage/vantage.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vantage)
install(DIRECTORY engine/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vantage/engine
        FILES_MATCHING PATTERN "*.h" PATTERN "yaml_fields.h" EXCLUDE PATTERN "backends" EXCLUDE)
install(DIRECTORY robots/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vantage/robots FILES_MATCHING PATTERN "*.h")
install(DIRECTORY planners/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vantage/planners FILES_MATCHING PATTERN "*.h")
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vantage/assets)
install(FILES robots/hrp2.yaml robots/pr2.yaml robots/rover.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/vantage/robots)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/vantage)
set(VANTAGE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Vantage)
install(EXPORT VantageTargets NAMESPACE Vantage:: DESTINATION ${VANTAGE_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/VantageConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/VantageConfig.cmake
                              INSTALL_DESTINATION ${VANTAGE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/VantageConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/VantageConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/VantageConfigVersion.cmake
        DESTINATION ${VANTAGE_CMAKE_DIR})
