# The recorder (hardware-free): frames and IMU samples from real-time threads to a SPEC §5 dump
# with its sidecars, through bounded lock-free rings and a writer thread (docs/recording.md).
deckhand_library(deckhand_recording recorder.cpp)
target_link_libraries(deckhand_recording PUBLIC deckhand_core)
