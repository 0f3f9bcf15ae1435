# contrib/c-firmware: the six leg controllers in plain C for QEMU's
# mps2-an386 (Cortex-M4F), for `hil run --transport qemu`.
#
#   make            build/leg.elf (and its size)
#   make clean      remove build/
#
# Needs Debian's gcc-arm-none-eabi (arm-none-eabi-gcc; no C library: the
# image brings its own startup and maths, and links only libgcc).

CROSS   ?= arm-none-eabi-
CC      := $(CROSS)gcc
SIZE    := $(CROSS)size
BUILD   := build
TARGET  := $(BUILD)/leg.elf

ARCH    := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
CFLAGS  := $(ARCH) -std=gnu11 -O2 -g3 \
           -ffreestanding -fno-common -ffunction-sections -fdata-sections \
           -fno-math-errno -fno-tree-loop-distribute-patterns \
           -Wall -Wextra -Werror -Wshadow -Wdouble-promotion -Wundef -Wstrict-prototypes \
           -MMD -MP $(EXTRA_CFLAGS)
LDFLAGS := $(ARCH) -nostdlib -nostartfiles -T link.ld \
           -Wl,--gc-sections -Wl,-Map=$(BUILD)/leg.map -Wl,--fatal-warnings
LDLIBS  := -lgcc

SRCS    := $(wildcard src/*.c)
OBJS    := $(SRCS:src/%.c=$(BUILD)/%.o)

.PHONY: all clean check-compiler

all: $(TARGET)

check-compiler:
	@command -v $(CC) >/dev/null 2>&1 || { \
	  echo "$(CC) not found: install Debian's gcc-arm-none-eabi (./dev setup does, or apt-get install -y --no-install-recommends gcc-arm-none-eabi)" >&2; \
	  exit 127; }

$(TARGET): $(OBJS) link.ld
	$(CC) $(LDFLAGS) -o $@ $(OBJS) $(LDLIBS)
	$(SIZE) $@

$(BUILD)/%.o: src/%.c Makefile | check-compiler $(BUILD)
	$(CC) $(CFLAGS) -c -o $@ $<

$(BUILD):
	mkdir -p $@

clean:
	rm -rf $(BUILD)

-include $(OBJS:.o=.d)
