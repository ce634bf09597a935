# The bundled sample (tools/make-sample.sh, the README's Quick start) rendered and replayed by the
# flavour's own deckhand binary (under qemu-user for the cross flavours): the summary's figures
# against ground truth, and the pose CSV's digest, which every architecture must reproduce
# byte for byte (issue 10).
deckhand_add_cli_test(NAME sample_replay SCRIPT sample_replay.cmake DIR sample_test
                      LABELS integration TIMEOUT 900)

# Area suites: tests/integration/<area>/.
deckhand_add_subdirectories()
