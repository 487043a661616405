# Run time against error: validation/pareto/pareto.cpp, a harness (not a ctest test)
# that shears one isotropic state of scenes/small_triaxial.toml once per knob setting; plot.py
# turns its files into validation/pareto/results.csv, pareto.png and the README's table.
add_executable(pareto validation/pareto/pareto.cpp)
target_link_libraries(pareto PRIVATE crumble_engine crumble_io CLI11::CLI11)
target_compile_definitions(pareto PRIVATE CRUMBLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
