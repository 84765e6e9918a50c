# phaselead-tune command line: bad grids / bad files give one-line errors and a non-zero exit; a
# tiny seeded study is reproducible and resumes from its cells.csv.
if(TARGET phaselead-tune)
  add_test(NAME tune.cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tune_cli.sh $<TARGET_FILE:phaselead-tune>
           ${CMAKE_CURRENT_BINARY_DIR}/tune_cli)
  set_tests_properties(tune.cli PROPERTIES TIMEOUT 300 LABELS tune)
endif()
