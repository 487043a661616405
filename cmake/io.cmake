# io: the edges to files. scene_toml reads and validates scene files into a SceneSpec,
# through toml_access (typed table access) and csv_import ([import] of packings written by other codes).
add_library(crumble_io STATIC src/io/toml_access.cpp src/io/scene_toml.cpp src/io/csv_import.cpp)
target_link_libraries(crumble_io PUBLIC crumble_core PRIVATE tomlplusplus::tomlplusplus)

if(CRUMBLE_TESTS)
  crumble_test(test_scene_toml SOURCES tests/io/test_scene_toml.cpp LIBS crumble_io)
  crumble_test(test_import SOURCES tests/io/test_import.cpp LIBS crumble_io)
  # Degenerate scenes: refused by the reader or build_simulation, or run as physics says.
  crumble_test(test_edge_cases SOURCES tests/io/test_edge_cases.cpp LIBS crumble_engine crumble_io)
endif()
