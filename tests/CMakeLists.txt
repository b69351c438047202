find_path(CATCH2_INCLUDE_DIR catch2/catch.hpp REQUIRED)
set(SPRINTSIM_TEST_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Real data for the regression tests (overridable at run time by SPRINTSIM_DATA)")

add_library(sprintsim_test_support STATIC support/support.cpp)
target_include_directories(sprintsim_test_support PUBLIC ${CATCH2_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sprintsim_test_support PUBLIC sprintsim::sprintsim)
target_compile_definitions(sprintsim_test_support PUBLIC
  SPRINTSIM_TEST_DATA_DEFAULT="${SPRINTSIM_TEST_DATA}"
  SPRINTSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Unit and derivative tests: no external data needed.
add_executable(sprintsim_unit_tests
  core/test_text.cpp
  core/test_output_guard.cpp
  core/test_interpolate.cpp
  core/test_reverse.cpp
  model/test_function.cpp
  model/test_osim_errors.cpp
  model/test_multibody.cpp
  model/test_coordinate_groups.cpp
  model/test_muscle_paths.cpp
  trial/test_storage.cpp
  trial/test_filter.cpp
  trial/test_events_emg.cpp
  synth/test_demo_roundtrip.cpp
  synth/test_synth.cpp
  muscle/test_degroote2016.cpp
  transcription/test_radau_layout.cpp
  transcription/test_double_integrator.cpp
  nlp/test_ipopt.cpp
  problem/test_skeletal_dynamics.cpp
  problem/test_torque_tracking.cpp
  problem/test_tracking_problem.cpp
  problem/test_contact_prefit.cpp
  analysis/test_solution_file.cpp
  analysis/test_solver_diagnostics.cpp
  analysis/test_verdict.cpp
  muscle/test_polynomial.cpp
  muscle/test_muscle_set.cpp
  contact/test_smooth_contact.cpp
  contact/test_drag_layout.cpp
  effects/test_effects.cpp
  study/test_schema.cpp
  diagnosis/test_diagnosis.cpp
  test_dependency_rule.cpp
  support/test_main.cpp)
target_link_libraries(sprintsim_unit_tests PRIVATE sprintsim_test_support)

# Regression tests on ../shared/data; exit code 77 (skipped) when it is absent.
add_executable(sprintsim_data_tests
  model/test_real_models.cpp
  preprocess/test_real_ik_id.cpp
  effects/test_real_effects.cpp
  preprocess/test_real_trial.cpp
  muscle/test_real_polynomials.cpp
  support/data_main.cpp)
target_link_libraries(sprintsim_data_tests PRIVATE sprintsim_test_support)

add_test(NAME unit COMMAND sprintsim_unit_tests "~[derivative]")
set_tests_properties(unit PROPERTIES LABELS unit)
add_test(NAME derivative COMMAND sprintsim_unit_tests "[derivative]")
set_tests_properties(derivative PROPERTIES LABELS derivative)
add_test(NAME regression_models COMMAND sprintsim_data_tests "[models]")
add_test(NAME regression_ik_id COMMAND sprintsim_data_tests "[ik_id]")
add_test(NAME derivative_full_model COMMAND sprintsim_data_tests "[derivative]")
add_test(NAME regression_trial COMMAND sprintsim_data_tests "[trial]")
set_tests_properties(regression_models regression_ik_id derivative_full_model regression_trial PROPERTIES
  LABELS regression SKIP_RETURN_CODE 77)
add_test(NAME cli COMMAND ${CMAKE_COMMAND} -DTRACK_SPRINT=$<TARGET_FILE:track_sprint>
  -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_work
  -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli_tests.cmake)
set_tests_properties(cli PROPERTIES LABELS unit)
# Malformed variants of every input format and bad options: exit 2, one line, no crash or hang,
# inputs unchanged.
add_test(NAME bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input/run_bad_input_tests.sh
  $<TARGET_FILE:track_sprint> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bad_input_work)
set_tests_properties(bad_input PROPERTIES LABELS unit TIMEOUT 600)
