# deckhand replay: raw dumps and sidecars in (SPEC §5), pose CSV out (SPEC §6), the estimator
# chosen by the target file.
deckhand_library(deckhand_replay
  sidecars.cpp
  raw_dump.cpp
  pose_csv.cpp
  estimator_factory.cpp
  replay_runner.cpp
  deck_replay.cpp
  truth.cpp
  plot.cpp
)
target_link_libraries(deckhand_replay PUBLIC deckhand_vision_nested deckhand_vision_tof deckhand_vision_moire deckhand_vision_hmarker deckhand_vision deckhand_config
                      deckhand_geometry deckhand_targets deckhand_core)
# --plot: the scripts' place in this source tree, the last place plot.cpp looks.
target_compile_definitions(deckhand_replay PRIVATE
  DECKHAND_TOOLS_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/tools")
