# PPM encoder firmware (ATmega328P, 16 MHz). Debian: gcc-avr avr-libc binutils-avr.
#   make                      build ppm-encoder.elf and ppm-encoder.hex in $(BUILD)
#   make flash PORT=/dev/ttyUSB0   program a Nano through its bootloader (needs avrdude)
# CMake builds the same ELF through this Makefile for the simavr tests.
MCU ?= atmega328p
F_CPU ?= 16000000UL
BUILD ?= build
CC = avr-gcc
OBJCOPY = avr-objcopy
SIZE = avr-size
CFLAGS = -mmcu=$(MCU) -DF_CPU=$(F_CPU) -std=c99 -Os -g -Wall -Wextra -Werror -Wshadow \
         -Wstrict-prototypes -ffunction-sections -fdata-sections
LDFLAGS = -mmcu=$(MCU) -Wl,--gc-sections

SRC = ppm_encoder.c
HDR = ppm_link.h

all: $(BUILD)/ppm-encoder.elf $(BUILD)/ppm-encoder.hex

$(BUILD)/ppm-encoder.elf: $(SRC) $(HDR) Makefile
	@mkdir -p $(BUILD)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $(SRC)
	$(SIZE) $@

$(BUILD)/ppm-encoder.hex: $(BUILD)/ppm-encoder.elf
	$(OBJCOPY) -O ihex -R .eeprom $< $@

flash: $(BUILD)/ppm-encoder.hex
	avrdude -p m328p -c arduino -P $(PORT) -b 115200 -U flash:w:$<:i

clean:
	rm -rf $(BUILD)

.PHONY: all flash clean
