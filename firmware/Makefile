# Build the firmware with Debian's AVR toolchain (gcc-avr, avr-libc); no Arduino core needed.
#   make            build/footpath.elf and build/footpath-synthetic.elf (+ .hex), checked against the chip's memory
#   make capture    run the synthetic build in simavr for SECONDS and write build/capture.bin (its UART bytes)
#   make flash PORT=/dev/ttyUSB0   upload with avrdude through the Optiboot bootloader
MCU      = atmega328p
F_CPU    = 16000000UL
# Flash left by the 512-byte Optiboot bootloader; RAM for data + bss, keeping 512 bytes for the stack.
FLASH_MAX = 32256
RAM_MAX   = 1536
SECONDS  ?= 5
CXX      = avr-g++
CXXFLAGS = -mmcu=$(MCU) -DF_CPU=$(F_CPU) -Os -std=gnu++11 -Wall -Wextra -Werror -ffunction-sections \
           -fdata-sections -fno-exceptions -Wl,--gc-sections -x c++
SRC      = footpath/footpath.ino footpath/config.h

all: build/footpath.hex build/footpath-synthetic.hex

build/footpath.elf: $(SRC)
	@mkdir -p build
	$(CXX) $(CXXFLAGS) footpath/footpath.ino -o $@
	@sh sim/check-size.sh $@ $(FLASH_MAX) $(RAM_MAX)

build/footpath-synthetic.elf: $(SRC)
	@mkdir -p build
	$(CXX) $(CXXFLAGS) -DFOOTPATH_SYNTHETIC footpath/footpath.ino -o $@
	@sh sim/check-size.sh $@ $(FLASH_MAX) $(RAM_MAX)

build/%.hex: build/%.elf
	avr-objcopy -O ihex -R .eeprom $< $@

build/uart-capture: sim/uart_capture.c
	@mkdir -p build
	cc -O2 -Wall -Wextra -Werror -I/usr/include/simavr sim/uart_capture.c -o $@ -lsimavr -lelf

capture: build/footpath-synthetic.elf build/uart-capture
	build/uart-capture build/footpath-synthetic.elf $(SECONDS) build/capture.bin

flash: build/footpath.hex
	avrdude -p $(MCU) -c arduino -P $(PORT) -b 115200 -U flash:w:$<:i

clean:
	rm -rf build

.PHONY: all capture flash clean
