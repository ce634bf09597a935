# Code that touches the kernel: one folder per device class (camera, serial, ppm, can, gpio),
# each a library deckhand_drv_<folder>. Nothing in src/ includes these except src/wiring/.
deckhand_add_subdirectories()
