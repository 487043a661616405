# The validation scripts that turn runs into the repository's tables, checked on run folders made
# from committed cases (Debian's /usr/bin/python3 with python3-numpy and python3-matplotlib):
# test NAME runs tests/validation/test_NAME.py SOURCE_DIR WORK_DIR.
foreach(name collect_matrix sensitivity_report sensitivity_defaults size_report prep_speed_report
             report_include instruction_mix)
  string(REPLACE "_" "-" work ${name})
  add_test(NAME ${name}
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/validation/test_${name}.py
                   ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/${work}-test)
endforeach()
