# Scenario sequences on the project renderer (also used by bench/hmarker and the tools).
add_library(hmarker_scenarios STATIC support/scenarios.cpp support/evaluate.cpp support/dump_eval.cpp)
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

# The cascade calibration (`deckhand hmarker calibrate`): fits, held-out renders, determinism;
# and the command itself (byte-identical reruns, bad input → exit 2 naming the file).
deckhand_add_test(NAME test_cascade_calibration
  SOURCES test_cascade_calibration.cpp
  LIBS deckhand_hmarker_calibration)
deckhand_add_cli_test(NAME hmarker_calibrate_cli SCRIPT hmarker_calibrate_cli.cmake
                      DIR hmarker_calibrate_cli LABELS integration TIMEOUT 300)

# Real photographs of H markers, read in place from the workplace's shared data (never copied
# into the project): $DECKHAND_SHARED_DIR/realdata/helipad or the nearest ancestor's
# shared/realdata/helipad (deckhand_shared_dir, cmake/Deckhand.cmake), or
# -DDECKHAND_REALDATA_DIR. Without it the test reports itself skipped (ctest lists it), not passed.
deckhand_shared_dir(_realdata realdata/helipad)
if(_realdata AND NOT EXISTS "${_realdata}/SOURCES.md")
  set(_realdata "")
endif()
set(DECKHAND_REALDATA_DIR "${_realdata}" CACHE PATH "Real helipad photographs (shared/realdata/helipad)")
if(NOT DECKHAND_REALDATA_DIR)
  message(WARNING "shared/realdata/helipad not found above ${PROJECT_SOURCE_DIR}: "
                  "test_hmarker_realdata will report itself skipped")
endif()
deckhand_add_test(NAME test_hmarker_realdata OPENCV
  SOURCES test_realdata.cpp
  LIBS deckhand_vision_hmarker deckhand_imageio)
if(TARGET test_hmarker_realdata)
  target_compile_definitions(test_hmarker_realdata PRIVATE
    DECKHAND_REALDATA_DIR="${DECKHAND_REALDATA_DIR}")
  set_tests_properties(test_hmarker_realdata PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()

# The ring cue (ring_cue.h) and the estimator's ring-only fixes under heavy occlusion (≈ 20 s: slow).
deckhand_add_test(NAME test_hmarker_ring LABELS unit slow
  SOURCES test_ring_cue.cpp
  LIBS deckhand_vision_hmarker hmarker_scenarios deckhand_alloc_counter)

# Issue 19 on renders: the contour stage, fitted proportions (a file off by 10 %), the ring
# measured or dropped, frame-filling H's with the ring cut, dark-on-light, no allocation.
deckhand_add_test(NAME test_hmarker_photo
  SOURCES test_photo.cpp
  LIBS deckhand_vision_hmarker hmarker_scenarios deckhand_alloc_counter)

# The small-marker search (upsampled patches) on renders of the real-photo helipad, with truth.
deckhand_add_test(NAME test_hmarker_small
  SOURCES test_small_marker.cpp
  LIBS deckhand_vision_hmarker hmarker_scenarios deckhand_alloc_counter)

# Developer tool (not a test): the detector on photographs (JPEG, PNG, PGM), one line each.
add_executable(hmarker_photo_tool hmarker_photo_tool.cpp)
target_link_libraries(hmarker_photo_tool PRIVATE deckhand_vision_hmarker deckhand_imageio)

# `deckhand detect` on photo-like renders of a folding landing mat by an independent renderer
# (tools/render-mat-photos.py: Python + OpenCV, host only): JPEG blocks, chroma bleed, folds,
# worn paint, clutter, large H's, unmodelled distortion; the user's target file off by a few
# per cent with its ring; a nominal pinhole. Issue 19's acceptance rule on them.
if(DECKHAND_HAVE_OPENCV AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME hmarker_mat_photos
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mat_photos_test.py
                   $<TARGET_FILE:deckhand> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/hmarker_mat_photos)
  set_tests_properties(hmarker_mat_photos PROPERTIES LABELS integration TIMEOUT 600)
endif()
# Integrity (issue 18): shuffled sweeps against no history, runs with long gaps, a wrong
# history, the validity of the prior, no allocation on the integrity paths.
deckhand_add_test(NAME test_hmarker_integrity
  SOURCES test_integrity.cpp
  LIBS deckhand_vision_hmarker hmarker_scenarios deckhand_alloc_counter)
# (c): σ per axis and altitude band on held-out sweeps; fails for σ doubled or halved (slow).
deckhand_add_test(NAME test_hmarker_sigma LABELS unit slow TIMEOUT 900
  SOURCES test_integrity_sigma.cpp
  LIBS deckhand_vision_hmarker hmarker_scenarios)
# Frames the project's renderer did not make (independent/h1_render.py, python3-opencv): the
# issue's judgement on an occluded independent-pose set and a gap sequence (slow).
deckhand_add_test(NAME test_hmarker_independent LABELS unit slow TIMEOUT 900
  SOURCES test_integrity_independent.cpp
  LIBS deckhand_vision_hmarker hmarker_scenarios)
