# libcompass example firmware, plain Make route (uses the library's sources.mk: LC_* variables).
#   make              build $(BUILD)/fw.elf
#   make run          run it under qemu-system-arm (mps2-an385), output on stdout
#   make BUILD=/tmp/x OPT=-Os PYTHON=$PWD/.venv/bin/python ...
# The calibration sequence (README.md): collect a log, fit it on the host, use it:
#   make collect      build $(BUILD)/collect.elf: streams the (simulated) sensor as CSV
#   make use CAL_DIR=dir   build $(BUILD)/use.elf with dir/lc_cal_device_params.h compiled in
HERE := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
LC_DIR ?= $(abspath $(HERE)/../../libcompass)
include $(LC_DIR)/sources.mk

BUILD  ?= $(HERE)/build/make
PYTHON ?= python3
COUNT  ?= 2000
CC     := arm-none-eabi-gcc
QEMU   ?= qemu-system-arm
OPT    ?= -O2

CPU     := -mcpu=cortex-m3 -mthumb
# The firmware's own flags (C99 with GNU extensions would do as well); the library's
# objects get $(LC_CFLAGS) on top (below).
CFLAGS  := $(CPU) $(OPT) -g -Wall -Wextra -Werror \
           -ffunction-sections -fdata-sections $(addprefix -I,$(LC_INCLUDES)) -I$(BUILD)
LDFLAGS := $(CPU) -nostartfiles -T $(HERE)/mps2_an385.ld -Wl,--gc-sections

COMMON := $(BUILD)/app/startup.o $(BUILD)/app/semihost.o $(BUILD)/app/lineout.o
LIB_OBJS := $(patsubst $(LC_DIR)/src/%.c,$(BUILD)/libcompass/%.o,$(LC_SOURCES))
OBJS := $(BUILD)/app/main.o $(COMMON) $(LIB_OBJS)
COLLECT_OBJS := $(BUILD)/app/collect.o $(BUILD)/app/sim_sensor.o $(COMMON)
USE_OBJS := $(BUILD)/use/use.o $(BUILD)/app/sim_sensor.o $(COMMON) $(LIB_OBJS)
CAL_DIR ?= $(BUILD)

.PHONY: all run collect use clean
all: $(BUILD)/fw.elf
collect: $(BUILD)/collect.elf
use: $(BUILD)/use.elf

$(BUILD)/log_data.h: $(HERE)/make_log.py
	@mkdir -p $(dir $@)
	$(PYTHON) $(HERE)/make_log.py --out $@ --count $(COUNT)

$(BUILD)/sim_data.h: $(HERE)/make_sim.py
	@mkdir -p $(dir $@)
	$(PYTHON) $(HERE)/make_sim.py $@

$(BUILD)/app/main.o: $(BUILD)/log_data.h
$(BUILD)/app/collect.o $(BUILD)/app/sim_sensor.o $(BUILD)/use/use.o: $(BUILD)/sim_data.h

$(BUILD)/app/%.o: $(HERE)/%.c $(wildcard $(HERE)/*.h) $(wildcard $(LC_INCLUDES)/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

# the image that uses the calibration: the header compassgen calibrate wrote, from CAL_DIR
$(BUILD)/use/use.o: $(HERE)/use.c $(CAL_DIR)/lc_cal_device_params.h $(wildcard $(HERE)/*.h) $(wildcard $(LC_INCLUDES)/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -I$(CAL_DIR) -c $< -o $@

$(BUILD)/libcompass/%.o: $(LC_DIR)/src/%.c $(wildcard $(LC_INCLUDES)/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(LC_CFLAGS) -c $< -o $@

$(BUILD)/fw.elf: $(OBJS) $(HERE)/mps2_an385.ld
	$(CC) $(LDFLAGS) -Wl,-Map=$(BUILD)/fw.map $(OBJS) -o $@
	arm-none-eabi-size $@

$(BUILD)/collect.elf: $(COLLECT_OBJS) $(HERE)/mps2_an385.ld
	$(CC) $(LDFLAGS) -Wl,-Map=$(BUILD)/collect.map $(COLLECT_OBJS) -o $@

$(BUILD)/use.elf: $(USE_OBJS) $(HERE)/mps2_an385.ld
	$(CC) $(LDFLAGS) -Wl,-Map=$(BUILD)/use.map $(USE_OBJS) -o $@

run: $(BUILD)/fw.elf
	$(QEMU) -M mps2-an385 -nographic -monitor none -serial none -chardev stdio,id=sh0 \
	    -semihosting-config enable=on,target=native,chardev=sh0 -kernel $<

clean:
	rm -rf $(BUILD)
