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
