# The hexapod firmware: the controller core of ../csrc and main.c, for one board.
#   make                      BOARD=lpc1752 (the robot): build/lpc1752/hexapod.{elf,bin}
#   make BOARD=mps2_an385     QEMU's Cortex-M3; TICKS=N runs N scripted ticks and exits
#   make BOARD=host           the same loop on the host against a scripted board
#   make BOARD=host BUILD=build/host-ubsan HOST_CFLAGS=-fsanitize=...   a checked host build
#   make OPT=-O3 ...          another optimisation level (same bits: -ffp-contract=off)
#   make DEFS="-DHX_WARMUP=1000 -DHX_BLEND=25 -DHX_PERIOD=5 -DFIL=1" ...   the image of a
#                             firmware-in-the-loop walk (docs/firmware.md)
#   make BOARD=mps2_an385 MAIN=check/darith_check.c BUILD=...   the soft-float check
#                             (tests/test_darith.py)
#   make size | run | clean
BOARD ?= lpc1752
comma := ,
TICKS ?= 0
OPT ?= -O2
BUILD ?= build/$(BOARD)$(if $(filter-out 0,$(TICKS)),-t$(TICKS))
MAIN ?= main.c
CORE := $(wildcard ../csrc/hx_*.c) ../csrc/dxl.c
SRC := $(MAIN) $(CORE) boards/$(BOARD)/board.c boards/common/cmd_text.c
WARN := -Wall -Wextra -Werror
CFLAGS_COMMON := -std=c99 $(OPT) -ffp-contract=off -fno-math-errno $(WARN) \
	-I../csrc -Iboards/common -DTICKS=$(TICKS) -MMD -MP $(DEFS)

ifeq ($(BOARD),host)
CC := gcc
CFLAGS := $(CFLAGS_COMMON) $(HOST_CFLAGS)
LDFLAGS := $(HOST_CFLAGS)
LDLIBS := -lm
OUT := $(BUILD)/hexapod
else
CC := arm-none-eabi-gcc
OBJCOPY := arm-none-eabi-objcopy
SIZE := arm-none-eabi-size
CPU := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
CFLAGS := $(CFLAGS_COMMON) $(CPU) -ffunction-sections -fdata-sections -ffreestanding \
	-fstack-usage
# the add, subtract, multiply and compares of boards/common/darith.S before libgcc's,
# which they call for the cases they leave to it (__real_*); boards/common/dpoly.S's
# polynomials before ../csrc/hx_poly.c's
WRAP := $(patsubst %,-Wl$(comma)--wrap=__aeabi_d%,add sub mul cmpeq cmplt cmple cmpge cmpgt) \
	-Wl,--wrap=hx_horner
LDFLAGS := $(CPU) -nostartfiles -Wl,--gc-sections -Wl,-Map=$(BUILD)/hexapod.map $(WRAP) \
	-Lboards/common -T boards/$(BOARD)/$(BOARD).ld
# sqrt and the soft-float routines from newlib/libgcc; nothing else from libm
LDLIBS := -lm -lc -lgcc
SRC += boards/common/startup.c boards/common/darith.S boards/common/dpoly.S
OUT := $(BUILD)/hexapod.elf
endif

OBJ := $(patsubst %,$(BUILD)/%.o,$(basename $(notdir $(SRC))))
vpath %.c $(sort $(dir $(SRC)))
vpath %.S $(sort $(dir $(SRC)))

.PHONY: all size run clean
all: $(OUT)$(if $(filter lpc1752,$(BOARD)), $(BUILD)/hexapod.bin)

$(BUILD)/%.o: %.c | $(BUILD)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/%.o: %.S | $(BUILD)
	$(CC) $(CPU) -MMD -MP -c $< -o $@

$(BUILD):
	mkdir -p $@

$(OUT): $(OBJ)
	$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@

$(BUILD)/hexapod.bin: $(OUT)
	$(OBJCOPY) -O binary $< $@
	python3 tools/lpc_checksum.py $@

-include $(OBJ:.o=.d)

size: $(OUT)
	$(SIZE) $(OUT)

# QEMU: the bus on stdin/stdout is left to the caller; this target just boots it
run: $(OUT)
	timeout 10 qemu-system-arm -M mps2-an385 -display none -monitor none \
		-semihosting-config enable=on,target=native -kernel $(OUT) \
		-serial null -serial stdio

clean:
	rm -rf build
