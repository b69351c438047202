cmake_minimum_required(VERSION 3.22)
project(sprintsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPRINTSIM_BUILD_TESTS "Build the Catch2 test suite" ON)
option(SPRINTSIM_BUILD_PYTHON "Build the pybind11 module sprintsim._core" ON)
option(SPRINTSIM_BUILD_APPS "Build the track_sprint command-line tool" ON)
option(SPRINTSIM_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(SPRINTSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(tinyxml2 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

set(SPRINTSIM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow)
if(SPRINTSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

option(SPRINTSIM_SHARED "Build libsprintsim as a shared library" ON)
if(SPRINTSIM_SHARED)
  set(SPRINTSIM_LIB_TYPE SHARED)
else()
  set(SPRINTSIM_LIB_TYPE STATIC)
endif()
add_library(sprintsim ${SPRINTSIM_LIB_TYPE}
  src/core/error.cpp
  src/core/interpolate.cpp
  src/core/output_guard.cpp
  src/core/text.cpp
  src/model/function.cpp
  src/model/osim_reader.cpp
  src/model/multibody.cpp
  src/model/inverse_dynamics.cpp
  src/model/station_kinematics.cpp
  src/model/simbody_system.cpp
  src/model/simbody_contact_reference.cpp
  src/contact/smooth_contact.cpp
  src/muscle/degroote2016.cpp
  src/muscle/equilibrium_avx2.cpp
  src/muscle/polynomial.cpp
  src/muscle/muscle_set.cpp
  src/transcription/radau.cpp
  src/transcription/layout.cpp
  src/nlp/ipopt_solver.cpp
  src/nlp/derivative_check.cpp
  src/contact/drag.cpp
  src/contact/foot_layout.cpp
  src/model/inverse_kinematics.cpp
  src/model/model_info.cpp
  src/model/coordinate_groups.cpp
  src/model/muscle_paths.cpp
  src/trial/storage.cpp
  src/trial/trc.cpp
  src/trial/external_loads.cpp
  src/trial/filter.cpp
  src/trial/quintic_spline.cpp
  src/trial/emg.cpp
  src/trial/events.cpp
  src/preprocess/loads.cpp
  src/preprocess/id_tool.cpp
  src/preprocess/ik_tool.cpp
  src/synth/demo_trial.cpp
  src/synth/phase.cpp
  src/synth/metrics.cpp
  src/synth/template_pose.cpp
  src/synth/template_grf.cpp
  src/synth/stance_foot.cpp
  src/synth/template.cpp
  src/synth/truth.cpp
  src/synth/lab.cpp
  src/synth/files.cpp
  src/synth/synth.cpp
  src/synth/effects_file.cpp
  src/synth/demo_run.cpp
  src/preprocess/trial_builder.cpp
  src/preprocess/muscle_polynomials.cpp
  src/preprocess/tracked_trial.cpp
  src/study/study_file.cpp
  src/study/schema.cpp
  src/study/prepare.cpp
  src/study/run.cpp
  src/study/check_study.cpp
  src/study/report_runner.cpp
  src/analysis/rmsd.cpp
  src/analysis/verdict.cpp
  src/analysis/run_folder.cpp
  src/analysis/solution_file.cpp
  src/analysis/solver_diagnostics.cpp
  src/effects/effect.cpp
  src/effects/builtin.cpp
  src/problem/skeletal_dynamics.cpp
  src/problem/torque_tracking.cpp
  src/problem/tracking_problem.cpp
  src/problem/contact_prefit.cpp
  src/diagnosis/candidates.cpp
  src/diagnosis/sensitivity.cpp
  src/diagnosis/where.cpp
  src/diagnosis/diagnose.cpp
  src/diagnosis/confirm.cpp
  src/diagnosis/probe.cpp
  src/diagnosis/report.cpp
  src/problem/tracking_structure.cpp
  src/problem/tracking_bounds.cpp
  src/problem/tracking_guess.cpp
  src/problem/tracking_hessian.cpp
  src/nlp/scaled_nlp.cpp
)
add_library(sprintsim::sprintsim ALIAS sprintsim)
target_include_directories(sprintsim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sprintsim PUBLIC Eigen3::Eigen
  PRIVATE SimTKsimbody SimTKmath SimTKcommon tinyxml2::tinyxml2 PkgConfig::IPOPT PkgConfig::TOMLPP nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX ${CMAKE_DL_LIBS})
target_compile_options(sprintsim PRIVATE ${SPRINTSIM_WARNINGS})
# Eigen parallelises its dense products with OpenMP when the file is built with -fopenmp (ours
# are, for the node loops): tiny products (the IK's JᵀJ, 138 × 29) then fork a team each, and on
# a busy machine every fork waits for a descheduled thread — the IK of the Dorn sprint took 75 s
# instead of 0.46 s beside another solve (docs/benchmarks.md, bench/bench_ik). Our parallelism is
# the node loops; Eigen's stays off (results unchanged: it splits the result, not the sums).
target_compile_definitions(sprintsim PUBLIC EIGEN_DONT_PARALLELIZE)
# Debian's Simbody is built without NDEBUG and its classes change layout with
# that flag (BUILD_NOTES.md pitfall 1): every file that includes Simbody must
# be compiled with NDEBUG undefined.
set_source_files_properties(src/model/simbody_system.cpp src/model/simbody_contact_reference.cpp
  PROPERTIES COMPILE_OPTIONS "-UNDEBUG")
# The four-lane muscle equilibrium (docs/theory.md eq. 69b) is compiled for AVX2 and FMA and
# called only where the CPU has both (checked at run time); elsewhere one MTU at a time.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/muscle/equilibrium_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
endif()
# `track_sprint report` (study::run_report) runs the Python report (python/sprintsim/report.py) with
# this interpreter and, from the build tree, this module path; SPRINTSIM_PYTHON overrides at run time.
if(Python_EXECUTABLE)
  set(_sprintsim_python "${Python_EXECUTABLE}")
else()
  set(_sprintsim_python "python3")
endif()
set_source_files_properties(src/study/report_runner.cpp PROPERTIES COMPILE_DEFINITIONS
  "SPRINTSIM_REPORT_PYTHON=\"${_sprintsim_python}\";SPRINTSIM_REPORT_PYTHONPATH=\"${CMAKE_SOURCE_DIR}/python:${CMAKE_BINARY_DIR}/python\"")
set_target_properties(sprintsim PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

if(SPRINTSIM_BUILD_APPS)
  add_executable(track_sprint apps/track_sprint/main.cpp apps/track_sprint/cli.cpp apps/track_sprint/commands.cpp)
  target_link_libraries(track_sprint PRIVATE sprintsim::sprintsim CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_options(track_sprint PRIVATE ${SPRINTSIM_WARNINGS})
  set_target_properties(track_sprint PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS track_sprint RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(NOT SKBUILD)
install(TARGETS sprintsim EXPORT sprintsimTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/sprintsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sprintsim)
install(EXPORT sprintsimTargets NAMESPACE sprintsim::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sprintsim)
configure_package_config_file(cmake/sprintsimConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sprintsimConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sprintsim)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sprintsimConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sprintsimConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/sprintsimConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sprintsim)
endif()

if(SPRINTSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPRINTSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SPRINTSIM_BUILD_PYTHON)
  add_subdirectory(bindings/python)
endif()
