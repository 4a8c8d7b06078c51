# Generated from compass.toml by compassgen 0.1.0 (spec SHA-256 f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit: change the spec and regenerate.
#
# The generated library for plain Make. In your firmware Makefile:
#
#   include path/to/<library>/sources.mk
#   SRCS   += $(LC_SOURCES)
#   CFLAGS += $(addprefix -I,$(LC_INCLUDES))
#   # the library's own C standard, for its objects only (your files keep your flags):
#   $(patsubst %.c,$(OBJDIR)/%.o,$(notdir $(LC_SOURCES))): CFLAGS += $(LC_CFLAGS)
#
# The variables are named after the prefix (LC_), so libraries generated with different
# prefixes build side by side. LC_DIR defaults to the directory of this file; set it
# before the include to override. No optimisation, warning or target flags are set here:
# yours apply.
ifndef LC_DIR
LC_DIR := $(patsubst %/,%,$(dir $(lastword $(MAKEFILE_LIST))))
endif
LC_SOURCES := \
    $(LC_DIR)/src/lc_atan2.c \
    $(LC_DIR)/src/lc_cal.c \
    $(LC_DIR)/src/lc_cal3d.c \
    $(LC_DIR)/src/lc_cal3d_online.c \
    $(LC_DIR)/src/lc_cal_fit.c \
    $(LC_DIR)/src/lc_cal_num.c \
    $(LC_DIR)/src/lc_compass.c \
    $(LC_DIR)/src/lc_disturbance.c \
    $(LC_DIR)/src/lc_fir.c \
    $(LC_DIR)/src/lc_frame.c \
    $(LC_DIR)/src/lc_heading.c \
    $(LC_DIR)/src/lc_iir.c \
    $(LC_DIR)/src/lc_limit.c \
    $(LC_DIR)/src/lc_mean.c \
    $(LC_DIR)/src/lc_median.c \
    $(LC_DIR)/src/lc_median_average.c \
    $(LC_DIR)/src/lc_median_average_block.c \
    $(LC_DIR)/src/lc_moving_average.c \
    $(LC_DIR)/src/lc_setreset.c \
    $(LC_DIR)/src/lc_wmm_table.c
LC_INCLUDES := $(LC_DIR)/include
LC_CFLAGS := -std=c99
