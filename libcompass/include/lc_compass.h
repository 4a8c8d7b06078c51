/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_compass: one step of the compass firmware loop (thesis, "Firmware flow"): per-axis
 * filters, per-sensor calibration, mounting rotation, tilt compensation, heading,
 * declination, magnetic disturbance detection, and a status word that says whether the
 * heading can be trusted.
 *
 * Frames (docs/frames.md): sensor axes -> per-sensor calibration -> axis map and
 * mounting rotation -> body frame -> heading. mag[] and accel[] are raw int16 samples
 * in sensor axes, at the scale the filters and calibrations were designed for; the
 * filters and both calibrations work in sensor axes; lc_heading applies the spec's axis
 * maps (sensor axes to body axes, x forward, y right, z down); the mounting rotation R
 * (body = R (axis map) sensor) is applied in each sensor's axes before that, as P^T R
 * P, which is the same.
 *
 * Filter chains (applied to each of the three axes, in order):
 *
 *   mag: median_average_block
 *   accel: median_average_block
 *
 * cal: the magnetometer calibration (lc_cal_params_t), e.g. loaded from flash, or
 * lc_cal_params_identity() when never calibrated (thesis: defaults when never
 * calibrated). The step checks the struct itself (lc_cal_params_check) on its first use
 * and again whenever its checksum field changes (so a re-sealed struct is checked
 * again; the CRC is not recomputed every step): a struct that fails is not applied (the
 * field is used uncorrected) and every step reports CAL_INVALID. The accelerometer
 * calibration and the mounting alignment are installed once with
 * lc_compass_set_accel_cal and lc_compass_set_alignment (after lc_compass_init, which
 * resets both to the identity): each is checked (lc_frame_check) and copied into the
 * state; a struct that fails the check is refused (its status returned, the installed
 * one kept).
 *
 * Output (lc_compass_output_t): mag_filtered and accel_filtered (sensor axes, after the
 * filters); mag_corrected and accel_corrected (sensor axes, after each sensor's
 * calibration and the mounting rotation: what lc_heading, the tilt check and the
 * disturbance check receive); lc_heading_t (magnetic and true heading as binary angles,
 * 65536 = 360 degrees; pitch and roll; the heading kernel's own status), the
 * disturbance measurements and the status word.
 *
 * Status word (returned and in out->status): LC_COMPASS_OK (0) only when the step
 * stands behind the heading; otherwise the bits say why:
 *
 *   LC_COMPASS_NOT_SETTLED (0x01): fewer steps since init than the settling length: the filters (and the disturbance check) have not settled
 *   LC_COMPASS_CAL_INVALID (0x02): the calibration struct failed its check (version, checksum, ranges): not applied, the field is used uncorrected
 *   LC_COMPASS_DISTURBED (0x04): magnetic disturbance: the field's magnitude or inclination is off its reference
 *   LC_COMPASS_TILT (0x08): tilt beyond the spec's max_tilt_deg (or no gravity)
 *   LC_COMPASS_NO_HEADING (0x10): the heading is undefined (out->heading.status says why)
 *   LC_COMPASS_HELD (0x20): the heading fields hold the last trusted heading (during a disturbance)
 *
 * Evaluation: both chains end in a block filter of 10 samples, whose outputs are new
 * only at a block's last sample (and at every sample of the first block). Only those
 * steps run the stages after the filters (calibration, heading, tilt and disturbance
 * checks); every other step returns the last evaluated step's output unchanged (kept in
 * the state): the same inputs would give the same output (after a corrupted state, the
 * stored bytes as they are, for at most 9 steps). The disturbance check's durations and
 * the hold count evaluations (one every 10 steps). A calibration struct changed between
 * blocks takes effect at the next block.
 *
 * Settling: lc_compass_init() starts the filters from empty windows (from zero for FIR
 * and IIR); the first 29 steps carry NOT_SETTLED: 9 (accel median_average_block) + 20
 * (disturbance minimum duration). TILT is set beyond 30 deg (compass.max_tilt_deg; the
 * heading itself is valid at any attitude). While DISTURBED the heading fields hold the
 * last trusted magnetic heading (plus the declination in use) for at most 200
 * evaluations, with HELD set; trusted is a step with status OK whose deviations are
 * within their tolerances.
 *
 * Error: the chain composes kernels whose bounds are stated in their headers and
 * manifest.json (filters in LSB of each axis, each correction 0.5 LSB against its
 * stored parameters, heading in degrees for the vectors it receives). Cost: the
 * accelerometer calibration and the alignment are one lc_cal_correct each per sensor,
 * skipped while they are the identity.
 *
 * State: lc_compass_state_t, one filter state per axis and filter, the settling count,
 * the calibration check, the installed accelerometer calibration and the alignment in
 * both sensors' axes, the disturbance detector and the held heading. Call
 * lc_compass_init() first. Any state content (corrupted RAM) gives defined behaviour.
 */
#ifndef LC_COMPASS_H
#define LC_COMPASS_H

#include <stdint.h>
#include "lc_median_average_block.h"
#include "lc_cal.h"
#include "lc_frame.h"
#include "lc_heading.h"
#include "lc_disturbance.h"

/* Status word bits (the step's return value and out->status; 0 = LC_COMPASS_OK). */
#define LC_COMPASS_OK 0x00u
#define LC_COMPASS_NOT_SETTLED 0x01u
#define LC_COMPASS_CAL_INVALID 0x02u
#define LC_COMPASS_DISTURBED 0x04u
#define LC_COMPASS_TILT 0x08u
#define LC_COMPASS_NO_HEADING 0x10u
#define LC_COMPASS_HELD 0x20u

/* Steps after lc_compass_init() that carry LC_COMPASS_NOT_SETTLED: 9 (accel median_average_block) + 20 (disturbance minimum duration). */
#define LC_COMPASS_SETTLE_SAMPLES 29u

/* Steps between evaluations after the first block (1: every step evaluates); the learning
   and the hold count evaluations. */
/* cppcheck-suppress misra-c2012-2.5 ; public API macro for users, not used inside the library */
#define LC_COMPASS_PERIOD 10u

typedef struct {
    int16_t mag_filtered[3];
    int16_t mag_corrected[3];
    int16_t accel_filtered[3];
    int16_t accel_corrected[3];
    lc_heading_t heading;
    lc_disturbance_t disturbance;
    uint16_t status;         /* LC_COMPASS_* bits, as returned */
} lc_compass_output_t;

typedef struct {
    lc_median_average_block_state_t mag_median_average_block[3];
    lc_median_average_block_state_t accel_median_average_block[3];
    uint32_t samples;        /* steps since init, saturating at LC_COMPASS_SETTLE_SAMPLES */
    uint32_t cal_checksum;   /* checksum field of the calibration struct last checked */
    uint8_t cal_checked;     /* 0: not yet, 1: valid, otherwise refused */
    lc_disturbance_state_t disturbance;
    lc_compass_output_t last;   /* the last evaluated step's output, repeated until the next */
    uint32_t hold_count;      /* evaluations the held heading has been reported */
    uint16_t held_magnetic;   /* the last trusted magnetic heading */
    uint8_t held_valid;
    lc_cal_params_t accel_cal;          /* accelerometer calibration (identity after init) */
    lc_cal_params_t mag_alignment;      /* the mounting rotation in magnetometer axes */
    lc_cal_params_t accel_alignment;    /* ... and in accelerometer axes */
    uint8_t accel_cal_active;           /* 1: accel_cal is not the identity (0: skipped) */
    uint8_t alignment_active;           /* 1: the alignment is not the identity (0: skipped) */
} lc_compass_state_t;

/* Reset every filter state, the settling count, the calibration check, the disturbance detector (the spec's reference);
   accelerometer calibration and alignment become the identity. */
void lc_compass_init(lc_compass_state_t *state);

/* Install the accelerometer calibration (a copy) after lc_frame_check(accel_cal,
   LC_FRAME_ACCEL) passed; otherwise return its status and keep the installed one. */
uint8_t lc_compass_set_accel_cal(lc_compass_state_t *state, const lc_cal_params_t *accel_cal);

/* Install the mounting alignment (body = R (axis map) sensor) after
   lc_frame_check(alignment, LC_FRAME_ALIGNMENT) passed; otherwise return its
   status and keep the installed one. */
uint8_t lc_compass_set_alignment(lc_compass_state_t *state, const lc_cal_params_t *alignment);

/* Run the chain on one sample set; returns the status word (out->status). */
uint16_t lc_compass_step(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t mag[3], const int16_t accel[3], lc_compass_output_t *out);

/* count sample sets: mag and accel hold xyz triples, out one result per set. */
void lc_compass_process(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t *mag, const int16_t *accel, lc_compass_output_t *out, uint32_t count);

/* The disturbance check's reference (see lc_disturbance_set_reference). */
void lc_compass_set_reference(lc_compass_state_t *state, uint16_t field, uint16_t gravity, int16_t inclination);

/* Learn the disturbance check's reference over its next `samples` evaluations (every step of the first block, then one every LC_COMPASS_PERIOD steps) (see lc_disturbance_learn). */
void lc_compass_learn_reference(lc_compass_state_t *state, uint16_t samples);

#endif /* LC_COMPASS_H */
