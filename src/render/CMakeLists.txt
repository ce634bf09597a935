# Reference-target renderer (issue 3): physically modelled MT-1 / H-1 frames with ground truth.
deckhand_library(deckhand_render
  depth_renderer.cpp
  det_math.cpp
  light_profile.cpp
  polygon.cpp
  pose_math.cpp
  random.cpp
  ray_table.cpp
  loop_renderer.cpp
  render_job.cpp
  renderer.cpp
  sensor.cpp
  shader_setup.cpp
  texture.cpp
)
target_link_libraries(deckhand_render PUBLIC deckhand_geometry deckhand_targets)
# -O3 for the per-pixel code only: GCC 12's -O2 cost model refuses to vectorise the PSF and
# sensor loops. Vectorising never reassociates floating point here (no -ffast-math), so the
# output bits do not change. (Not for the string-handling files: GCC 12's -O3 -Wrestrict false
# positive on std::string concatenation.)
set_source_files_properties(renderer.cpp sensor.cpp PROPERTIES COMPILE_OPTIONS -O3)
# The loop renderer's per-pixel loops are branch-free clamps and selects; GCC if-converts (and
# then vectorises) floating-point compares only without -ftrapping-math. FP exception flags are
# never read here, so the results are the same bits.
set_source_files_properties(loop_renderer.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
