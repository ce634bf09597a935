# Cascade calibration on renders (`deckhand hmarker calibrate`): its own library because it
# drives the renderer, and the vision library must not depend on the renderer (the daemon links
# vision, not render). The render-free part, the measurement and the fits, is
# cascade_calibration.cpp in deckhand_vision_hmarker.
deckhand_library(deckhand_hmarker_calibration render_calibration.cpp)
target_link_libraries(deckhand_hmarker_calibration PUBLIC deckhand_vision_hmarker deckhand_render)
