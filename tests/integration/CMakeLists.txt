# The bundled sample (tools/make-sample.sh, the README's Quick start) rendered and replayed by the
# flavour's own deckhand binary (under qemu-user for the cross flavours): the summary's figures
# against ground truth, and the pose CSV's digest, which every architecture must reproduce
# byte for byte (issue 10).
add_test(NAME sample_replay
         COMMAND ${CMAKE_COMMAND} -DDECKHAND=$<TARGET_FILE:deckhand>
                 "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                 -DDIR=${PROJECT_BINARY_DIR}/sample_test -DSRC=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/sample_replay.cmake)
set_tests_properties(sample_replay PROPERTIES LABELS integration TIMEOUT 900)

# Area suites: tests/integration/<area>/.
deckhand_add_subdirectories()
