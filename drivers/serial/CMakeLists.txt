deckhand_library(deckhand_drv_serial serial_port.cpp serial_link.cpp termios2.cpp)
target_link_libraries(deckhand_drv_serial PUBLIC deckhand_core)
# termios2 needs the kernel's <asm/termbits.h>, whose struct termios clashes with glibc's.
set_source_files_properties(termios2.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
