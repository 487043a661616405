# The validation scripts that turn runs into the repository's tables, checked on run folders made
# from committed cases (Debian's /usr/bin/python3 with python3-numpy).
add_test(NAME collect_matrix
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/validation/test_collect_matrix.py
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/collect-matrix-test)
add_test(NAME sensitivity_report
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/validation/test_sensitivity_report.py
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/sensitivity-report-test)
add_test(NAME size_report
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/validation/test_size_report.py
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/size-report-test)
add_test(NAME prep_speed_report
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/validation/test_prep_speed_report.py
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/prep-speed-report-test)
add_test(NAME report_include
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/validation/test_report_include.py
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/report-include-test)
add_test(NAME sensitivity_defaults
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/validation/test_sensitivity_defaults.py
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/sensitivity-defaults-test)
