# One entry of the fault list (tests/faults.cmake): every pattern must select a test, then the
# selected tests must pass. Arguments: -DPROGRAM=gtest binary -DEMULATOR=qemu (may be empty)
# -DPATTERNS=comma-separated gtest filter patterns
string(REPLACE "," ";" patterns "${PATTERNS}")
foreach(p ${patterns})
  execute_process(COMMAND ${EMULATOR} ${PROGRAM} --gtest_list_tests --gtest_filter=${p}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE listed)
  # Listed tests are the indented lines under their suite.
  if(NOT rc EQUAL 0 OR NOT listed MATCHES "\n  [A-Za-z]")
    message(FATAL_ERROR "fault list: '${p}' selects no test in ${PROGRAM} (renamed?)")
  endif()
endforeach()
string(REPLACE "," ":" filter "${PATTERNS}")
execute_process(COMMAND ${EMULATOR} ${PROGRAM} --gtest_filter=${filter} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fault list: ${PROGRAM} --gtest_filter=${filter} failed (exit ${rc})")
endif()
