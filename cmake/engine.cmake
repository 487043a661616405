# engine: the Scene, neighbour search, one time step, the protocol and the run's files.
add_library(crumble_engine STATIC
  src/neighbors/neighbor_grid.cpp
  src/engine/engine.cpp
  src/engine/verlet_list.cpp
  src/engine/forces.cpp
  src/engine/pair_passes.cpp
  src/engine/stored_energy.cpp
  src/engine/unbalanced_ratio.cpp
  src/engine/contact_law_pass.cpp
  src/engine/instruction_set.cpp
  src/engine/kernels.cpp
  src/engine/advance.cpp
  src/engine/ball_pass.cpp
  src/engine/divergence_checks.cpp
  src/engine/time_step.cpp
  src/engine/state_hash.cpp
  src/engine/scene_build.cpp
  src/protocol/measure.cpp
  src/protocol/stages.cpp
  src/io/run_output.cpp
  src/io/checkpoint.cpp
  src/io/prepared.cpp)
target_link_libraries(crumble_engine PUBLIC crumble_core crumble_bond crumble_breakage crumble_specimen)

if(CRUMBLE_TESTS)
  crumble_test(test_contact_linear SOURCES tests/property/test_contact_linear.cpp LIBS crumble_core)
  crumble_test(test_contact_law SOURCES tests/property/test_contact_law.cpp LIBS crumble_core)
  crumble_test(test_leapfrog SOURCES tests/property/test_leapfrog.cpp LIBS crumble_core)
endif()

if(CRUMBLE_TESTS)
  crumble_test(test_analytic SOURCES validation/test_analytic.cpp
               LIBS crumble_engine crumble_io)
  crumble_test(test_chung_ooi SOURCES validation/chung_ooi/test_chung_ooi.cpp LIBS crumble_engine)
  # The sweeps behind validation/chung_ooi/figures.py (not a test by itself).
  add_executable(chung_ooi_curves validation/chung_ooi/chung_ooi_curves.cpp)
  target_link_libraries(chung_ooi_curves PRIVATE crumble_engine)
  # Makes the figures and the table against the paper's digitised curves, and fails only if one is
  # missing or empty: a report, not a physics check (test_chung_ooi asserts the benchmark's cases).
  add_test(NAME chung_ooi_figures
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/validation/chung_ooi/figures.py
                   --curves $<TARGET_FILE:chung_ooi_curves> ${CMAKE_BINARY_DIR}/chung-ooi-figures)
  set_tests_properties(chung_ooi_figures PROPERTIES LABELS report)
endif()

if(CRUMBLE_TESTS)
  crumble_test(test_determinism SOURCES tests/golden/test_determinism.cpp LIBS crumble_engine)
endif()

# Benchmark (not a ctest test): ns per ball-step of a scene file, a dense pressed pack, and the
# pack's scaling with N; with VTK it can write frames as `crumble run` does (crumble_frames,
# defined in cli.cmake).
add_executable(bench_engine validation/bench/bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE crumble_engine crumble_io)
if(CRUMBLE_VTK)
  target_link_libraries(bench_engine PRIVATE crumble_frames)
  target_compile_definitions(bench_engine PRIVATE CRUMBLE_HAVE_VTK)
endif()

if(CRUMBLE_TESTS)
  crumble_test(test_protocol SOURCES tests/golden/test_protocol.cpp LIBS crumble_engine)
endif()

if(CRUMBLE_TESTS)
  find_package(Threads REQUIRED)
  crumble_test(test_golden SOURCES tests/golden/test_golden.cpp LIBS crumble_engine crumble_io Threads::Threads)
  set_tests_properties(test_golden PROPERTIES TIMEOUT 3000)
endif()

# Stability stress test (not a ctest test): dt / dt_crit from 0.5 to 2.
add_executable(stability validation/bench/stability.cpp)
target_link_libraries(stability PRIVATE crumble_engine)
target_include_directories(stability PRIVATE ${PROJECT_SOURCE_DIR}/tests)

if(CRUMBLE_TESTS)
  crumble_test(test_checkpoint SOURCES tests/io/test_checkpoint.cpp LIBS crumble_engine)
  crumble_test(test_ledger_order SOURCES tests/property/test_ledger_order.cpp LIBS crumble_engine)
  crumble_test(test_divergence SOURCES tests/property/test_divergence.cpp LIBS crumble_engine)
  crumble_test(test_skips SOURCES tests/golden/test_skips.cpp LIBS crumble_engine crumble_io)
  crumble_test(test_stage_start SOURCES tests/golden/test_stage_start.cpp LIBS crumble_engine)
endif()

if(CRUMBLE_TESTS)
  crumble_test(test_prepared SOURCES tests/io/test_prepared.cpp LIBS crumble_engine)
  crumble_test(test_import_box SOURCES tests/io/test_import_box.cpp LIBS crumble_engine crumble_io)
endif()
