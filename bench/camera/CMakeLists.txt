# The V4L2 driver's own per-frame cost (DQBUF bookkeeping, FramePool lend/reclaim, QBUF),
# against the scripted device of the unit tests so the kernel's share is not in the figure.
deckhand_add_bench(bench_camera bench_camera.cpp
                   ${PROJECT_SOURCE_DIR}/tests/unit/camera/fake_v4l2_device.cpp)
target_include_directories(bench_camera PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/camera)
target_link_libraries(bench_camera PRIVATE deckhand_drv_camera deckhand_core)
