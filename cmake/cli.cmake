# The `crumble` command, at build/bin/crumble.
add_executable(crumble src/cli/main.cpp)
target_link_libraries(crumble PRIVATE crumble_engine crumble_io CLI11::CLI11)
if(CRUMBLE_VTK)
  target_link_libraries(crumble PRIVATE crumble_vtk)
  target_compile_definitions(crumble PRIVATE CRUMBLE_HAVE_VTK)
endif()
