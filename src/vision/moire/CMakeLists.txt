# The moiré pose estimator (seed 000, issue 4): lights, planar pose, fixed-point DFT stage,
# unwrapping, exact refraction. Hardware-free; no OpenCV (tests compare against it).
deckhand_library(deckhand_vision_moire
  fixed_point.cpp
  phase_dft.cpp
  refraction.cpp
  light_detector.cpp
  light_identify.cpp
  planar_pose.cpp
  window_sampler.cpp
  window_phase.cpp
  unwrap.cpp
  moire_attitude.cpp
  pose_covariance.cpp
  history_prior.cpp
  moire_settings.cpp
  moire_estimator.cpp
)
target_link_libraries(deckhand_vision_moire PUBLIC deckhand_vision deckhand_geometry deckhand_targets
                      deckhand_core)
