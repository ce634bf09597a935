deckhand_add_test(NAME test_telemetry SOURCES test_mavlink.cpp
  LIBS deckhand_telemetry deckhand_alloc_counter)
# The independent peer: node-mavlink decodes the packets test_telemetry wrote (CI: npm ci in
# tests/unit/telemetry/node first). Cross flavours write the file under qemu; node runs on the
# host, so this also checks the encoder's byte order on ARM and i686.
set_tests_properties(test_telemetry PROPERTIES FIXTURES_SETUP mavlink_packets)
find_program(DECKHAND_NODE node)
find_program(DECKHAND_NPM npm)
if(DECKHAND_NODE AND DECKHAND_NPM)
  # Installs the pinned node-mavlink (package-lock.json) once, before the peer test runs.
  add_test(NAME test_telemetry_npm_ci
    COMMAND sh -c "test -d node_modules/node-mavlink || ${DECKHAND_NPM} ci --no-audit --no-fund --loglevel=error"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/node)
  set_tests_properties(test_telemetry_npm_ci PROPERTIES LABELS unit FIXTURES_SETUP node_mavlink
                       RESOURCE_LOCK npm_node_mavlink)
  add_test(NAME test_telemetry_node
    COMMAND ${DECKHAND_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/node/check_packets.mjs
            ${PROJECT_BINARY_DIR}/tests/unit/telemetry/mavlink_packets.bin
            ${PROJECT_BINARY_DIR}/tests/unit/telemetry/mavlink_packets.json)
else()
  add_test(NAME test_telemetry_node COMMAND ${CMAKE_COMMAND} -E echo
           "node not found: install nodejs (tools/deps/ekf.txt) and run npm ci in ${CMAKE_CURRENT_SOURCE_DIR}/node")
  set_tests_properties(test_telemetry_node PROPERTIES WILL_FAIL FALSE PASS_REGULAR_EXPRESSION "^$")
endif()
set_tests_properties(test_telemetry_node PROPERTIES LABELS unit
                     FIXTURES_REQUIRED "mavlink_packets;node_mavlink")
