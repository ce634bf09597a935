# Reference-target renderer (issue 3): physically modelled MT-1 / H-1 frames with ground truth.
deckhand_library(deckhand_render
  det_math.cpp
  polygon.cpp
  pose_math.cpp
  random.cpp
  renderer.cpp
  sensor.cpp
  texture.cpp
)
target_link_libraries(deckhand_render PUBLIC deckhand_geometry deckhand_targets)
# -O3: GCC 12's -O2 cost model refuses to vectorise the PSF and sensor loops. Vectorising never
# reassociates floating point here (no -ffast-math), so the output bits do not change.
target_compile_options(deckhand_render PRIVATE -O3)
