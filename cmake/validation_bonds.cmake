# Validation cases of the parallel bond through the whole engine:
# validation/test_bond_cases.cpp, table in validation/README.md.
crumble_test(test_bond_cases SOURCES validation/test_bond_cases.cpp LIBS crumble_engine crumble_io crumble_oracle)
