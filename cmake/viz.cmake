# viz: the paper's Figs. 3-9 as PNGs from run folders (viz/figures.py, matplotlib).
# The test runs figures.py with Debian's /usr/bin/python3, which needs python3-matplotlib
# (python3-numpy comes with it); no build step, so no target here.
add_test(NAME figures
         COMMAND ${PROJECT_SOURCE_DIR}/tests/viz/test_figures.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/viz-test)

if(CRUMBLE_VTK)
  # crumble-render --movie on a short crushing run; needs an X display (the test command runs
  # ctest under xvfb-run) and Pillow (python3-pil, which python3-matplotlib brings).
  add_test(NAME movie COMMAND ${PROJECT_SOURCE_DIR}/tests/viz/test_movie.sh ${PROJECT_SOURCE_DIR}
           $<TARGET_FILE:crumble> $<TARGET_FILE:crumble-render> ${CMAKE_BINARY_DIR}/movie-test)
endif()

# viz/paraview/open_run.py (a run in ParaView) is checked by tests/viz/test_paraview.sh (with
# tests/viz/check_paraview.py, tests/viz/data/fragments_scene.toml, fragments_balls.csv,
# fragments_bonds.csv and make_contacts.py) outside ctest: on Debian 12 ParaView cannot be
# installed beside libvtk9-dev, which this build needs, so CI runs it last, as
#   tools/with-paraview.sh tests/viz/test_paraview.sh "$(pwd)" build/bin/crumble build/paraview-test
