# Validation cases of the parallel bond through the whole engine (issue 3):
# validation/test_bond_cases.cpp, table in validation/README_bonds.md.
crumble_test(test_bond_cases SOURCES validation/test_bond_cases.cpp LIBS crumble_engine crumble_io)
target_include_directories(test_bond_cases PRIVATE ${PROJECT_SOURCE_DIR}/tests)
