# A program that uses an installed Vantage, the way another project would:
#   cmake --install build --prefix P
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=P && cmake --build build-consumer
#   build-consumer/score_views [WORLD]
# (tests/install_test.sh does this in the test suite.)
cmake_minimum_required(VERSION 3.25)
project(vantage_consumer LANGUAGES CXX)

find_package(Vantage 0.1 CONFIG REQUIRED)

add_executable(score_views score_views.cpp)
target_compile_features(score_views PRIVATE cxx_std_20)
# The engine for the views; the planners for their parameter files (pulling in the robots library too).
target_link_libraries(score_views PRIVATE Vantage::engine Vantage::planners)
