# A program that drives the crumble engine through its installed CMake package:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build
#   build/run_scene PREFIX/share/crumble/scenes/bonded_pair_tension.toml
# (PREFIX: where crumble was installed, /usr for the Debian package.)
cmake_minimum_required(VERSION 3.25)
project(crumble_run_scene LANGUAGES CXX)

find_package(crumble 0.1 REQUIRED)

add_executable(run_scene run_scene.cpp)
target_link_libraries(run_scene PRIVATE crumble::engine)
