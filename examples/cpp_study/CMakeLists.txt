# A C++ program that uses the installed sprintsim: find_package, link, run a small study.
#   cmake -S examples/cpp_study -B build/cpp_study -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build/cpp_study && build/cpp_study/run_study STUDY.toml OUTPUT_DIR
cmake_minimum_required(VERSION 3.22)
project(sprintsim_cpp_study CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sprintsim 0.1 REQUIRED CONFIG)
add_executable(run_study main.cpp)
target_link_libraries(run_study PRIVATE sprintsim::sprintsim)
