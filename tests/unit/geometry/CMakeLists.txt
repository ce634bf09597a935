deckhand_add_test(NAME test_geometry SOURCES test_pose.cpp test_camera_model.cpp test_target_file.cpp
  LIBS deckhand_geometry deckhand_targets)
