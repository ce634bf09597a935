# 32-bit x86 for the Intel Atom Z530 class (Bonnell, in-order, SSSE3, no x86-64) that flies on
# AscTec Pelican-class vehicles.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR i686)
set(DECKHAND_TRIPLE i686-linux-gnu)
set(CMAKE_C_COMPILER ${DECKHAND_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${DECKHAND_TRIPLE}-g++)
set(CMAKE_FIND_ROOT_PATH /usr/${DECKHAND_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# -mfpmath=sse: the x87 unit's 80-bit intermediates would make replay output differ from the
# other architectures; SSE2 doubles round exactly like x86-64 and ARM.
set(CMAKE_C_FLAGS_INIT "-march=bonnell -mtune=bonnell -mfpmath=sse -msse2")
set(CMAKE_CXX_FLAGS_INIT "-march=bonnell -mtune=bonnell -mfpmath=sse -msse2")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-i386-static)
