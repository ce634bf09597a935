# Vision: the estimator interface here, one folder per estimator (moire/, hmarker/, ...).
deckhand_library(deckhand_vision pose_estimator.cpp)
target_link_libraries(deckhand_vision PUBLIC deckhand_geometry deckhand_targets)
deckhand_add_subdirectories()
