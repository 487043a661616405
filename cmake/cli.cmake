# The `crumble` command, at build/bin/crumble.
if(CRUMBLE_VTK)
  # The run's VTK time series, from the engine's Scene (io floor: engine + vtk below it).
  add_library(crumble_frames STATIC src/io/scene_frames.cpp)
  target_link_libraries(crumble_frames PUBLIC crumble_engine crumble_vtk)
endif()
# The oracle: published cases for other codes and the judge of their results (above the engine).
add_library(crumble_oracle STATIC src/oracle/oracle.cpp src/oracle/csv_table.cpp src/oracle/impact_cases.cpp
            src/oracle/paper_materials.cpp src/oracle/bonded_pair.cpp src/oracle/bond_cases.cpp
            src/oracle/crush_cases.cpp src/oracle/triaxial_cases.cpp src/oracle/impact_yade.cpp src/oracle/bond_yade.cpp)
target_link_libraries(crumble_oracle PUBLIC crumble_core crumble_specimen)
add_executable(crumble src/cli/main.cpp)
# The commit the binary is built from (summary.json, checkpoints, --version), found at every
# build: generated/crumble_commit.hpp, rewritten only when the commit changes.
set(CRUMBLE_COMMIT_HEADER ${CMAKE_BINARY_DIR}/generated/crumble_commit.hpp)
add_custom_target(crumble_commit
                  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CRUMBLE_COMMIT_HEADER}
                          -P ${PROJECT_SOURCE_DIR}/cmake/commit.cmake
                  BYPRODUCTS ${CRUMBLE_COMMIT_HEADER} VERBATIM)
add_dependencies(crumble crumble_commit)
target_include_directories(crumble PRIVATE ${CMAKE_BINARY_DIR}/generated)
# Both commands print the project's version and that commit with --version.
target_compile_definitions(crumble PRIVATE CRUMBLE_VERSION="${PROJECT_VERSION}")
if(CRUMBLE_VTK)
  add_dependencies(crumble-render crumble_commit)
  target_include_directories(crumble-render PRIVATE ${CMAKE_BINARY_DIR}/generated)
  target_compile_definitions(crumble-render PRIVATE CRUMBLE_VERSION="${PROJECT_VERSION}")
endif()
target_link_libraries(crumble PRIVATE crumble_engine crumble_io crumble_oracle CLI11::CLI11)
if(CRUMBLE_VTK)
  target_link_libraries(crumble PRIVATE crumble_frames)
  target_compile_definitions(crumble PRIVATE CRUMBLE_HAVE_VTK)
endif()

if(CRUMBLE_VTK AND CRUMBLE_TESTS)
  crumble_test(test_analyze SOURCES tests/io/test_analyze.cpp LIBS crumble_frames)
  crumble_test(test_frame_contacts SOURCES tests/io/test_frame_contacts.cpp LIBS crumble_frames)
endif()

if(CRUMBLE_TESTS)
  add_test(NAME cli COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/test_cli.sh ${PROJECT_SOURCE_DIR}
           $<TARGET_FILE:crumble> ${CMAKE_BINARY_DIR}/cli-test)
  # The YADE scripts run through a stand-in of YADE's Python interface (no YADE needed), and
  # tools/oracle-yade.sh (which runs them in YADE) is checked for its refusals.
  add_test(NAME oracle COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/test_oracle.sh $<TARGET_FILE:crumble>
           ${CMAKE_BINARY_DIR}/oracle-test ${PROJECT_SOURCE_DIR}/tests/cli/yade_standin.py
           ${PROJECT_SOURCE_DIR}/tools/oracle-yade.sh)
  # The triaxial case: eight runs of a few minutes each, two at a time (one ctest of its own).
  add_test(NAME oracle_triaxial COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/test_oracle_triaxial.sh $<TARGET_FILE:crumble>
           ${CMAKE_BINARY_DIR}/oracle-triaxial-test)
  set_tests_properties(oracle_triaxial PROPERTIES PROCESSORS 2 TIMEOUT 2400)
  # The spread behind the crush case's bands, one perturbed run and the two speeds: each within
  # the bands, and the perturbation moves the result (validation/oracle_spread.py).
  add_test(NAME oracle_spread COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/validation/oracle_spread.py
           $<TARGET_FILE:crumble> ${CMAKE_BINARY_DIR}/oracle-spread-test --runs 1)
endif()

if(CRUMBLE_TESTS)
  add_test(NAME resume COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/test_resume.sh ${PROJECT_SOURCE_DIR}
           $<TARGET_FILE:crumble> ${CMAKE_BINARY_DIR}/resume-test)
  set_tests_properties(resume PROPERTIES TIMEOUT 1200)
endif()

if(CRUMBLE_TESTS)
  add_test(NAME prepared COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/test_prepared.sh ${PROJECT_SOURCE_DIR}
           $<TARGET_FILE:crumble> ${CMAKE_BINARY_DIR}/prepared-test $<TARGET_FILE:bench_engine>)
  set_tests_properties(prepared PROPERTIES TIMEOUT 600)
  # validation/run_matrix.sh's job states from the folders alone (a dry run, no crumble).
  add_test(NAME run_matrix_status COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/test_run_matrix_status.sh
           ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/run-matrix-status-test)
  # validation/size_study.sh's plan of cases (a dry run, no crumble).
  add_test(NAME size_study_plan COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/test_size_study_plan.sh
           ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/size-study-plan-test)
endif()

if(CRUMBLE_TESTS)
  # SIGKILL at 3 random moments (fixed seed) of the default scene sheared to 1%, each followed by
  # --resume: the end is bit-identical to the run that never stopped (tools/kill-resume-test.sh).
  add_test(NAME kill_resume COMMAND ${PROJECT_SOURCE_DIR}/tools/kill-resume-test.sh --kills 3 --seed 1
           --set stage.shear.axial_strain=0.01 --crumble $<TARGET_FILE:crumble>
           --work ${CMAKE_BINARY_DIR}/kill-resume-test)
  set_tests_properties(kill_resume PROPERTIES TIMEOUT 1200)
endif()
