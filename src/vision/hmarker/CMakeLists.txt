# The "H" landing-marker detector and pose (issue 5, Lin et al.). Hardware-free; nothing here
# allocates per frame (tests/unit/hmarker checks it with AllocationScope).
deckhand_library(deckhand_vision_hmarker
  image_buffers.cpp
  histogram_threshold.cpp
  edlines.cpp
  planar_pnp.cpp
  h_model.cpp
  h_identify.cpp
  edge_refine.cpp
  cascade.cpp
  corner_baseline.cpp
  small_marker.cpp
  hmarker_detector.cpp
  ring_cue.cpp
  hmarker_settings.cpp
  hmarker_integrity.cpp
  hmarker_estimator.cpp
  cascade_calibration.cpp
)
target_link_libraries(deckhand_vision_hmarker PUBLIC deckhand_vision deckhand_geometry
                      deckhand_targets deckhand_core)
# Cascade calibration on renders: a library of its own (it needs the renderer; this one must not).
add_subdirectory(calibration)
