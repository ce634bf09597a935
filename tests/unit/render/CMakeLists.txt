deckhand_add_test(NAME test_render
  SOURCES test_det_math.cpp test_random.cpp test_ruling.cpp test_sensor.cpp test_renderer.cpp
          test_render_job.cpp
  LIBS deckhand_render deckhand_alloc_counter)
# Renders and measures frames: ~20 s here, minutes under qemu: "slow" (skipped by sanitizers).
deckhand_add_test(NAME test_render_physics
  SOURCES test_moire_physics.cpp test_h_physics.cpp
  LIBS deckhand_render LABELS unit slow)

# The command line, through the emulator on cross flavours (COMMAND deckhand is the target).
set(cams ${PROJECT_SOURCE_DIR}/config/cameras)
set(tgts ${PROJECT_SOURCE_DIR}/config/targets)
add_test(NAME deckhand_render_help COMMAND deckhand render --help)
set_tests_properties(deckhand_render_help PROPERTIES
  PASS_REGULAR_EXPRESSION "--trajectory.*--realistic.*--occluder-height-m")
add_test(NAME deckhand_render_bad_trajectory
  COMMAND deckhand render --camera ${cams}/cam-moire.toml --target ${tgts}/mt1.toml
          --trajectory ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_trajectory.csv
          --out ${CMAKE_CURRENT_BINARY_DIR}/bad.yuyv)
set_tests_properties(deckhand_render_bad_trajectory PROPERTIES
  PASS_REGULAR_EXPRESSION "bad_trajectory.csv:4: column yaw_deg: 'north' is not a finite number")
add_test(NAME deckhand_render_one_frame
  COMMAND deckhand render --camera ${cams}/cam-pelican.toml --target ${tgts}/h1.toml
          --pose 0.1,-0.05,-1.5,3,-2,40 --occluder 0,0,0.1,0,0.1,0.1 --occluder-height-m 0.2
          --clutter 5 --rain 3 --out ${CMAKE_CURRENT_BINARY_DIR}/one.grey)
set_tests_properties(deckhand_render_one_frame PROPERTIES
  PASS_REGULAR_EXPRESSION "1 frame 752x480 GREY")
set_tests_properties(deckhand_render_help deckhand_render_bad_trajectory deckhand_render_one_frame
  PROPERTIES LABELS unit)

# The loop renderer (issue 20: the simulator's camera path) against the full renderer, the
# sensor model, and the moiré and H estimators' accuracy goals on its frames: "slow".
deckhand_add_test(NAME test_loop_renderer SOURCES test_loop_renderer.cpp
  LIBS deckhand_render deckhand_vision_moire deckhand_vision_hmarker deckhand_vision_nested
       hmarker_scenarios deckhand_alloc_counter
  LABELS unit slow TIMEOUT 900)
