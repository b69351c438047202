# A consumer of the installed sprintsim: find_package, link, run.
cmake_minimum_required(VERSION 3.22)
project(sprintsim_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sprintsim 0.1 REQUIRED CONFIG)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE sprintsim::sprintsim)
