# The answers of docs/GUIDE.md's exercises, read from the guide and checked against the model's
# closed forms and against runs: tests/guide/test_guide.cpp.
crumble_test(test_guide SOURCES tests/guide/test_guide.cpp LIBS crumble_engine crumble_io)
