# Install rules and the systemd unit (cmake/Packaging.cmake, docs/packaging.md), without root:
# `cmake --install` into a staging tree, the staged daemon config checked by the flavour's own
# binary (under qemu-user for cross flavours), the staged unit checked against issue 8's list.
# The .deb itself (lintian, apt install, upgrade, purge) is tools/ci.d/deb.sh, which needs root.
set(stage ${CMAKE_CURRENT_BINARY_DIR}/stage)
add_test(NAME packaging_install_stage
         COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DSTAGE=${stage}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/stage_install.cmake)
set_tests_properties(packaging_install_stage PROPERTIES FIXTURES_SETUP packaging_stage
                     LABELS unit RESOURCE_LOCK packaging_stage)
add_test(NAME packaging_check_config
         COMMAND deckhand run --check-config --config ${stage}/etc/deckhand/deckhand.toml)
set_tests_properties(packaging_check_config PROPERTIES FIXTURES_REQUIRED packaging_stage
                     LABELS unit RESOURCE_LOCK packaging_stage
                     PASS_REGULAR_EXPRESSION "config .*/etc/deckhand/deckhand.toml: ok")
add_test(NAME packaging_unit_policy
         COMMAND ${CMAKE_COMMAND} -DUNIT=${stage}/lib/systemd/system/deckhand.service
                 -DDEB_ARCH=${DECKHAND_DEB_ARCH} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_unit.cmake)
set_tests_properties(packaging_unit_policy PROPERTIES FIXTURES_REQUIRED packaging_stage
                     LABELS unit RESOURCE_LOCK packaging_stage)
