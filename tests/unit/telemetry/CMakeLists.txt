deckhand_add_test(NAME test_telemetry SOURCES test_mavlink.cpp test_mavlink_parser.cpp
  test_clock_sync.cpp test_landing_target.cpp
  LIBS deckhand_telemetry deckhand_alloc_counter)
# The independent peer, both ways (CI: npm ci in tests/unit/telemetry/node first):
#  - node-mavlink decodes the packets test_telemetry wrote (what deckhand sends);
#  - node-mavlink encodes every message deckhand reads, test_telemetry_node_read decodes them.
# Cross flavours write and read the files under qemu; node runs on the host, so this also
# checks the codec's byte order on ARM and i686.
deckhand_add_test(NAME test_telemetry_node_read SOURCES test_node_peer.cpp
  LIBS deckhand_telemetry)
set_tests_properties(test_telemetry PROPERTIES FIXTURES_SETUP mavlink_packets)
set(_node_packets ${PROJECT_BINARY_DIR}/tests/unit/telemetry/node_packets.bin)
find_program(DECKHAND_NODE node)
find_program(DECKHAND_NPM npm)
if(DECKHAND_NODE AND DECKHAND_NPM)
  # Installs the pinned node-mavlink (package-lock.json) once, before the peer tests run.
  add_test(NAME test_telemetry_npm_ci
    COMMAND sh -c "test -d node_modules/node-mavlink || ${DECKHAND_NPM} ci --no-audit --no-fund --loglevel=error"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/node)
  set_tests_properties(test_telemetry_npm_ci PROPERTIES LABELS unit FIXTURES_SETUP node_mavlink
                       RESOURCE_LOCK npm_node_mavlink)
  add_test(NAME test_telemetry_node
    COMMAND ${DECKHAND_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/node/check_packets.mjs
            ${PROJECT_BINARY_DIR}/tests/unit/telemetry/mavlink_packets.bin
            ${PROJECT_BINARY_DIR}/tests/unit/telemetry/mavlink_packets.json)
  add_test(NAME test_telemetry_node_encode
    COMMAND ${DECKHAND_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/node/encode_packets.mjs
            ${_node_packets} ${_node_packets}.txt)
  set_tests_properties(test_telemetry_node_encode PROPERTIES LABELS unit
                       FIXTURES_REQUIRED node_mavlink FIXTURES_SETUP node_encoded)
else()
  foreach(t test_telemetry_node test_telemetry_node_encode)
    add_test(NAME ${t} COMMAND ${CMAKE_COMMAND} -E echo
             "node not found: install nodejs (tools/deps/ekf.txt) and run npm ci in ${CMAKE_CURRENT_SOURCE_DIR}/node")
    set_tests_properties(${t} PROPERTIES PASS_REGULAR_EXPRESSION "^$" LABELS unit)
  endforeach()
endif()
set_tests_properties(test_telemetry_node PROPERTIES LABELS unit
                     FIXTURES_REQUIRED "mavlink_packets;node_mavlink")
if(TEST test_telemetry_node_read)
  set_tests_properties(test_telemetry_node_read PROPERTIES FIXTURES_REQUIRED node_encoded
                       ENVIRONMENT "DECKHAND_NODE_PACKETS=${_node_packets}")
endif()
