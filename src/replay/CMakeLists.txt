# deckhand replay: raw dumps and sidecars in (SPEC §5), pose CSV out (SPEC §6), the estimator
# chosen by the target file.
deckhand_library(deckhand_replay
  sidecars.cpp
  raw_dump.cpp
  pose_csv.cpp
  estimator_factory.cpp
  replay_runner.cpp
  truth.cpp
)
target_link_libraries(deckhand_replay PUBLIC deckhand_vision_moire deckhand_vision_hmarker deckhand_vision deckhand_config
                      deckhand_geometry deckhand_targets deckhand_core)
