# The recorder (hardware-free): frames and IMU samples from real-time threads to a SPEC §5 dump
# with its sidecars, through bounded lock-free rings and a writer thread (docs/recording.md);
# taps.h wraps the daemon's sources for `deckhand run --record`.
deckhand_library(deckhand_recording recorder.cpp taps.cpp)
target_link_libraries(deckhand_recording PUBLIC deckhand_pipeline deckhand_core)
# Recorder::Impl holds types from recorder.cpp's anonymous namespace, which GCC accepts only in
# the main file of a translation unit.
set_source_files_properties(recorder.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
