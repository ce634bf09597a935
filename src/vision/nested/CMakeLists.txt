# Nested targets (issue 20): the family-independent handover between an outer and an inner
# marker inside one PoseEstimator, and the glue that builds one for each family.
deckhand_library(deckhand_vision_nested
  nested_frames.cpp
  nested_handover.cpp
  nested_estimator.cpp
  nested_settings.cpp
  nested_factory.cpp
)
target_link_libraries(deckhand_vision_nested PUBLIC deckhand_vision_moire deckhand_vision_hmarker
                      deckhand_vision deckhand_geometry deckhand_targets deckhand_config
                      deckhand_core)
