# breakage: fragments (connected components of the intact-bond graph, Boost.Graph), the mass
# PSD and the breakage indices of MODEL section 6 (paper Eqs. 1-3).
add_library(crumble_breakage STATIC
  src/breakage/fragments.cpp
  src/breakage/psd.cpp)
target_link_libraries(crumble_breakage PUBLIC crumble_core PRIVATE Boost::headers)

if(CRUMBLE_TESTS)
  crumble_test(test_fragments SOURCES tests/property/test_fragments.cpp LIBS crumble_breakage)
endif()

# Timing program (not a test): median time of find_fragments on a paper-sized specimen.
add_executable(bench_fragments validation/bench/fragments_timing.cpp)
target_link_libraries(bench_fragments PRIVATE crumble_breakage)
