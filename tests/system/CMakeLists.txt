# System tests: real Debian kernels in qemu-system-x86_64 (vmtest.py, docs/system-tests.md).
# One boot per kernel target runs every scenario; each scenario is then its own ctest test that
# reads the boot's results (ctest fixtures), so `ctest -L system` lists them one by one.
if(CMAKE_CROSSCOMPILING OR NOT DECKHAND_STATIC OR NOT DECKHAND_SANITIZE STREQUAL "")
  message(STATUS "system tests: not registered in this flavour (the VM runs the static x86-64 "
                 "deckhand of the release/debug flavours)")
  return()
endif()

# The ArduCopter SITL scenarios (no VM: the SITL runs on the host beside deckhand).
add_subdirectory(sitl)

find_program(DECKHAND_PYTHON3 python3)
set(vmtest ${CMAKE_CURRENT_SOURCE_DIR}/vmtest.py)
if(NOT DECKHAND_PYTHON3)
  add_test(NAME system_harness COMMAND sh -c "echo 'system tests need python3'; exit 1")
  set_tests_properties(system_harness PROPERTIES LABELS "system")
  message(WARNING "system tests: python3 not found; the system_harness test will fail")
  return()
endif()

# The harness's host-side pieces, without booting (fast: label unit).
add_test(NAME system_harness_selftest COMMAND ${DECKHAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_vmtest.py)
set_tests_properties(system_harness_selftest PROPERTIES LABELS unit TIMEOUT 60)

# Re-run CMake when scenarios come or go, or their directives change.
file(GLOB scenario_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.sh)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${scenario_files} ${vmtest})

# Scenarios that inject a fault into a real driver: also in the fault list (tests/faults.cmake).
set(kFaultScenarios camera_unplug can_faults daemon_run)

set(extra_tools)
if(TARGET deckhand-libcamera)
  list(APPEND extra_tools --tool $<TARGET_FILE:deckhand-libcamera>)
endif()

foreach(target generic rt)
  execute_process(COMMAND ${DECKHAND_PYTHON3} ${vmtest} list --target ${target}
                  OUTPUT_VARIABLE listing ERROR_VARIABLE list_error RESULT_VARIABLE list_rc)
  if(NOT list_rc EQUAL 0)
    message(FATAL_ERROR "tests/system: ${list_error}")
  endif()
  string(REPLACE "\n" ";" lines "${listing}")
  set(names)
  set(total_s 240)  # boot, initramfs, results disk
  foreach(line ${lines})
    if(line MATCHES "^([^\t]+)\t([0-9]+)$")
      list(APPEND names ${CMAKE_MATCH_1})
      math(EXPR total_s "${total_s} + ${CMAKE_MATCH_2} + 30")
    endif()
  endforeach()
  set(results ${CMAKE_CURRENT_BINARY_DIR}/${target})
  add_test(NAME system_boot_${target}
           COMMAND ${DECKHAND_PYTHON3} ${vmtest} boot --target ${target}
                   --build-dir ${PROJECT_BINARY_DIR} --results ${results} ${extra_tools})
  set_tests_properties(system_boot_${target} PROPERTIES LABELS "system;slow"
                       TIMEOUT ${total_s} FIXTURES_SETUP vm_${target})
  foreach(name ${names})
    add_test(NAME system.${target}.${name}
             COMMAND ${DECKHAND_PYTHON3} ${vmtest} check --results ${results} --scenario ${name}
                     --build-dir ${PROJECT_BINARY_DIR})
    set(labels "system;slow")
    if(name IN_LIST kFaultScenarios)
      list(APPEND labels fault)
    endif()
    set_tests_properties(system.${target}.${name} PROPERTIES LABELS "${labels}" TIMEOUT 120
                         FIXTURES_REQUIRED vm_${target})
  endforeach()
endforeach()
