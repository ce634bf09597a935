add_library(deckhand_geometry STATIC camera_model.cpp camera_file.cpp pose.cpp)
target_link_libraries(deckhand_geometry PUBLIC deckhand_core deckhand_config)
