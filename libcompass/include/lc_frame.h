/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_frame: from sensor axes to the body frame (docs/frames.md). The magnetometer
 * calibration, the accelerometer calibration and the mounting alignment are all a
 * lc_cal_params_t (version, CRC-32, ranges: lc_cal.h), told apart by the method code;
 * lc_frame_check accepts a struct for one use only, and lc_frame_alignment_sensor gives
 * the mounting rotation in each sensor's axes.
 *
 *   sensor axes -> per-sensor calibration -> axis map and mounting rotation -> body frame -> heading
 *
 * Per-sensor calibration (sensor axes): corrected = M (raw - offset), lc_cal_correct.
 * Magnetometer: hard and soft iron (methods identity, min/max, ellipse, ellipsoid,
 * sphere). Accelerometer: offset, gain and cross-axis per axis, M symmetric (identity,
 * six-position, tumble; compassgen calibrate --sensor accel).
 *
 * Axis map P (compile time, the spec's [heading]): body axis i = sign * sensor axis;
 * magnetometer +x, +y, +z, accelerometer +x, +y, +z. Mounting rotation R (run time):
 * body = R (P v), R in Q14 (method alignment, shift 1, offset 0), one R for both
 * sensors: the step applies P^T R P to each sensor before the heading's axis map, which
 * is R after it.
 *
 * LC_FRAME_ACCEL limits (spec [accelerometer]): every gain within 15 % of 8192 / 256 =
 * 32 (corrected counts per raw count), every cross-axis term at most 5 % of its row's
 * gain; an identity struct (never calibrated) is accepted as it is. LC_FRAME_ALIGNMENT:
 * a rotation within the rounding of Q14 entries (columns orthonormal within 2^-13, det
 * > 0), at most 10 deg (plus the rounding of the Q14 trace: 1.5 LSB). Integer
 * arithmetic only, every intermediate bounded: uint32 gains and cross-axis products (<
 * 2^31), int32 dot products (< 2^31), int64 determinant.
 *
 * No state; reentrant.
 */
#ifndef LC_FRAME_H
#define LC_FRAME_H

#include <stdint.h>
#include "lc_cal.h"

/* What a calibration struct is for (lc_frame_check's kind, lc_frame_alignment_sensor's sensor). */
#define LC_FRAME_MAG 0u
#define LC_FRAME_ACCEL 1u
#define LC_FRAME_ALIGNMENT 2u

/* LC_CAL_OK, or why params must not be used as a `kind` struct: lc_cal_params_check's
   statuses, LC_CAL_ERR_PARAMS (a method of another kind, an alignment not in Q14 or with
   an offset, an unknown kind), LC_CAL_ERR_RANGE (outside the spec's limits: gain,
   cross-axis, no rotation, angle). */
lc_cal_status_t lc_frame_check(const lc_cal_params_t *params, uint8_t kind);

/* out = the alignment in one sensor's axes: P^T R P for LC_FRAME_MAG (the magnetometer's
   axis map P), any other value the accelerometer's; offset 0, sealed. out may be alignment. */
void lc_frame_alignment_sensor(const lc_cal_params_t *alignment, uint8_t sensor, lc_cal_params_t *out);

/* 1 when lc_cal_correct with params returns its input unchanged (zero offsets, unit
   matrix at a shift of 1..15), else 0. */
uint8_t lc_frame_is_identity(const lc_cal_params_t *params);

#endif /* LC_FRAME_H */
