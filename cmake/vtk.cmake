# vtk: ParaView frames (.vtp + .pvd), reading frames back, and the off-screen renderer.
add_library(crumble_vtk STATIC
  src/io/vtk_frames.cpp
  src/io/vtk_read.cpp)
target_link_libraries(crumble_vtk PUBLIC crumble_core VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                      PRIVATE VTK::CommonMisc VTK::IOXMLParser)  # vtkErrorCode; .pvd reading

find_package(ZLIB REQUIRED)  # the CRC of the animated PNG's chunks
add_executable(crumble-render viz/render_frame.cpp viz/apng.cpp)
target_link_libraries(crumble-render PRIVATE crumble_vtk CLI11::CLI11 VTK::RenderingCore
                      VTK::RenderingOpenGL2 VTK::IOImage ZLIB::ZLIB)
# Registers the OpenGL2 backend; without it vtkRenderWindow::New() returns null. Not
# VTK::InteractionStyle: an off-screen render has no interactor, and linking it makes the
# configure step fail (its private FiltersExtraction -> ParallelDIY -> VTK::mpi chain needs an
# MPI::MPI_C target that find_package(VTK) does not create).
vtk_module_autoinit(TARGETS crumble-render MODULES VTK::RenderingOpenGL2)

if(CRUMBLE_TESTS)
  crumble_test(test_vtk_frames
    SOURCES tests/io/test_vtk_frames.cpp
    LIBS crumble_vtk VTK::IOXMLParser VTK::IOImage)
  # The RenderFrame tests run crumble-render as a child process.
  add_dependencies(test_vtk_frames crumble-render)
  target_compile_definitions(test_vtk_frames PRIVATE
                             CRUMBLE_RENDER_EXE="$<TARGET_FILE:crumble-render>")
  # They need an X display, so they form their own ctest entry: exit 77 (skipped) without
  # DISPLAY; the project's test command runs ctest under `xvfb-run -a`, where they run.
  set_tests_properties(test_vtk_frames PROPERTIES ENVIRONMENT "GTEST_FILTER=-RenderFrame.*")
  add_test(NAME render_frame COMMAND test_vtk_frames --gtest_filter=RenderFrame.*
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(render_frame PROPERTIES SKIP_RETURN_CODE 77)
endif()

if(CRUMBLE_TESTS)
  # The animated PNG writer of crumble-render --movie, alone.
  crumble_test(test_apng SOURCES tests/viz/test_apng.cpp viz/apng.cpp
               LIBS VTK::IOImage VTK::CommonDataModel ZLIB::ZLIB)
  target_include_directories(test_apng PRIVATE ${PROJECT_SOURCE_DIR}/viz)
endif()
