# 32-bit ARM, hard float, Cortex-A class with NEON (Cortex-A7/A9/A53 in AArch32 mode).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(DECKHAND_TRIPLE arm-linux-gnueabihf)
set(CMAKE_C_COMPILER ${DECKHAND_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${DECKHAND_TRIPLE}-g++)
set(CMAKE_FIND_ROOT_PATH /usr/${DECKHAND_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# VFPv4 without FMA contraction (-ffp-contract=off is set project-wide) keeps doubles bit-identical
# to x86-64 SSE2; NEON is available for the integer vision kernels.
set(CMAKE_C_FLAGS_INIT "-march=armv7-a -mfpu=neon-vfpv4 -mfloat-abi=hard -mthumb")
set(CMAKE_CXX_FLAGS_INIT "-march=armv7-a -mfpu=neon-vfpv4 -mfloat-abi=hard -mthumb")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm-static)
