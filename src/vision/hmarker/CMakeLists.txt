# The "H" landing-marker detector and pose (issue 5, Lin et al.). Hardware-free; nothing here
# allocates per frame (tests/unit/hmarker checks it with AllocationScope).
deckhand_library(deckhand_vision_hmarker
  image_buffers.cpp
  histogram_threshold.cpp
  edlines.cpp
  planar_pnp.cpp
  h_model.cpp
  h_identify.cpp
  h_contour.cpp
  h_shape_fit.cpp
  edge_refine.cpp
  cascade.cpp
  corner_baseline.cpp
  small_marker.cpp
  hmarker_detector.cpp
  ring_cue.cpp
  hmarker_settings.cpp
  hmarker_integrity.cpp
  target_measure.cpp
  hmarker_estimator.cpp
  cascade_calibration.cpp
)
target_link_libraries(deckhand_vision_hmarker PUBLIC deckhand_vision deckhand_geometry
                      deckhand_targets deckhand_core)
# Cascade calibration on renders: a library of its own (it needs the renderer; this one must not).
add_subdirectory(calibration)
# The per-pixel loops (smoothing, Sobel, the adaptive mask, run labelling) are integer code that
# GCC vectorises at -O3 and not at -O2 (its "very cheap" cost model): 2-4x on a 1280x800 frame
# (docs/performance.md). Integer results are the same; the floating-point code in these files
# keeps -ffp-contract=off and no -ffast-math, so the same segments come out everywhere.
if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  set_source_files_properties(edlines.cpp small_marker.cpp h_contour.cpp PROPERTIES COMPILE_OPTIONS "-O3")
endif()
