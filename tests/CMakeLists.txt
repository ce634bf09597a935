# tests/unit/<area>/        one gtest program per area, label "unit"
# tests/integration/<area>/ whole-pipeline tests, label "integration"
# tests/system/             real kernels in qemu, label "system"
foreach(kind unit integration system)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/CMakeLists.txt)
    add_subdirectory(${kind})
  endif()
endforeach()
# The fault-injection suite as one list (label "fault"), over the programs above.
include(${CMAKE_CURRENT_SOURCE_DIR}/faults.cmake)
