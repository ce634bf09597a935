deckhand_library(deckhand_dronecan dronecan.cpp transfer.cpp messages.cpp node.cpp candump_log.cpp)
target_link_libraries(deckhand_dronecan PUBLIC deckhand_core deckhand_config)
