# io: the edges to files. scene_toml reads and validates scene files into a SceneSpec (SPEC 8).
add_library(crumble_io STATIC src/io/scene_toml.cpp)
target_link_libraries(crumble_io PUBLIC crumble_core PRIVATE tomlplusplus::tomlplusplus)

if(CRUMBLE_TESTS)
  crumble_test(test_scene_toml SOURCES tests/io/test_scene_toml.cpp LIBS crumble_io)
endif()
