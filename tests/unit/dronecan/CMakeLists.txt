deckhand_add_test(NAME test_dronecan SOURCES test_dronecan.cpp test_can_config.cpp
  LIBS deckhand_dronecan deckhand_alloc_counter)
# Independent peers: can-utils' log2long and python3-can (tools/deps/links.txt).
deckhand_add_test(NAME test_dronecan_peer SOURCES test_dronecan_peer.cpp
  LIBS deckhand_dronecan)
