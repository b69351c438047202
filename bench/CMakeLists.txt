add_executable(bench_inverse_dynamics bench_inverse_dynamics.cpp)
target_link_libraries(bench_inverse_dynamics PRIVATE sprintsim::sprintsim)
target_compile_definitions(bench_inverse_dynamics PRIVATE SPRINTSIM_BENCH_DEFAULT_MODEL="${CMAKE_SOURCE_DIR}/../shared/data/dorn2012_sprint/model/JA1_SCALED.osim")
