deckhand_library(deckhand_drv_systemd sd_notify.cpp)
    target_link_libraries(deckhand_drv_systemd PUBLIC deckhand_core)
