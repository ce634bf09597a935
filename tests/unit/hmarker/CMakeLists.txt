# Scenario sequences on the project renderer (also used by bench/hmarker and the tools).
add_library(hmarker_scenarios STATIC support/scenarios.cpp support/evaluate.cpp)
target_include_directories(hmarker_scenarios PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(hmarker_scenarios PUBLIC deckhand_render deckhand_vision deckhand_geometry deckhand_targets)

deckhand_add_test(NAME test_hmarker
  SOURCES test_threshold.cpp test_edlines.cpp test_planar_pnp.cpp test_estimator.cpp
  LIBS deckhand_vision_hmarker hmarker_scenarios deckhand_alloc_counter)

# Independent references (host only): OpenCV's solvePnP.
deckhand_add_test(NAME test_hmarker_opencv OPENCV
  SOURCES test_pnp_opencv.cpp
  LIBS deckhand_vision_hmarker hmarker_scenarios deckhand_alloc_counter)

# Developer tool (not a test): renders scenario frames and prints what each stage found.
add_executable(hmarker_devtool hmarker_devtool.cpp)
target_link_libraries(hmarker_devtool PRIVATE deckhand_vision_hmarker hmarker_scenarios)
target_compile_definitions(hmarker_devtool PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Accuracy against the issue's goals on renderer sequences (a few hundred frames): slow.
deckhand_add_test(NAME test_hmarker_accuracy LABELS unit slow TIMEOUT 900
  SOURCES test_accuracy.cpp
  LIBS deckhand_vision_hmarker hmarker_scenarios)

# deckhand replay with the H estimator, through the estimator factory (src/replay).
deckhand_add_test(NAME test_hmarker_replay
  SOURCES test_replay_hmarker.cpp
  LIBS deckhand_replay hmarker_scenarios)
