# bond: the parallel-bond kernel (MODEL section 3, src/physics/bond_parallel.hpp, header-only because
# the engine calls it per bond per step) and its property tests.
add_library(crumble_bond INTERFACE)
target_link_libraries(crumble_bond INTERFACE crumble_core)

if(CRUMBLE_TESTS)
  crumble_test(test_bond_parallel
    SOURCES ${PROJECT_SOURCE_DIR}/tests/property/test_bond_parallel.cpp
    LIBS crumble_bond)
endif()
