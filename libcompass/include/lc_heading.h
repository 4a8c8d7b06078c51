/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_heading: tilt-compensated magnetic and true heading at any attitude, plus pitch
 * and roll (thesis (2-5)) for display.
 *
 * Axes and signs: body x forward, y right, z down. Heading is the direction of the body
 * x axis projected on the horizontal plane, clockwise from magnetic north seen from
 * above: 0 = north, 16384 = east (90 deg), 32768 = south, 49152 = west. The spec maps
 * the sensors to body axes: magnetometer body x = +sensor x, body y = +sensor y, body z
 * = +sensor z; accelerometer body x = +sensor x, body y = +sensor y, body z = +sensor
 * z. The accelerometer value is the specific force a MEMS accelerometer reports: at
 * rest it points up, so a level device reads about (0, 0, -1 g) in body axes. Down =
 * -accelerometer.
 *
 * Frames (docs/frames.md): sensor axes -> per-sensor calibration -> axis map and
 * mounting rotation -> body frame -> heading. This kernel applies the axis maps: mag[3]
 * and acc[3] are in sensor axes, calibrated (in lc_compass_step also turned by the
 * mounting rotation), int16_t counts, any scale (only directions matter; each vector is
 * scaled by a power of two internally), -32768 included.
 *
 * Method (no Euler angles, so roll beyond +-90 deg and upside down work): e = down x
 * mag (east), n = e x down (north), heading = atan2(e_x |down|, n_x). The cross product
 * d x m is exact (int32 products, int64 sums) on the normalised vectors (largest
 * |component| in [2^14, 2^15]); |down| is a rounded integer square root; the pair (e_x
 * |down|, (e x down)_x) is exact in int64; the final pair is reduced to 16 bits and
 * goes to lc_atan2_32.
 *
 * Outputs (lc_heading_t, binary angles, 65536 = 360 deg, 1 LSB = 0.00549316406 deg):
 *   magnetic      uint16_t, [0, 65536)
 *   true_heading  uint16_t, magnetic + declination, wrapped; declination -1 deg (given in the spec) = -182 LSB, until lc_heading_set_declination() replaces it
 *   pitch         int16_t, [-16384, 16384] = [-90, 90] deg, > 0 nose up: atan(-d_x / sqrt(d_y^2 + d_z^2))
 *   roll          int16_t, [-16384, 16384] = [-90, 90] deg, > 0 right side down: atan(d_y / sqrt(d_x^2 + d_z^2))
 *   status        as returned
 *
 * where d is the down vector (-accelerometer) in body axes.
 *
 * (2-5) pitch and roll are display values only: roll beyond 90 deg folds back (roll 150
 * reads 30).
 *
 * Status (the return value; heading fields are 0 unless OK):
 *   LC_HEADING_OK (0): heading valid
 *   LC_HEADING_NO_GRAVITY (1): accelerometer vector is zero: heading, pitch and roll undefined (all 0)
 *   LC_HEADING_NO_FIELD (2): magnetometer vector is zero: heading undefined (0); pitch and roll valid
 *   LC_HEADING_FIELD_VERTICAL (3): field parallel to gravity (d x m = 0): heading undefined (0); pitch and roll valid
 *   LC_HEADING_AXIS_VERTICAL (4): body x axis vertical (pitch +-90 deg): heading undefined (0); pitch and roll valid
 *
 * Error against the float64 evaluation of the same algorithm on the same inputs, proven
 * for every input where the status is OK (independent of tilt, inclination and field
 * magnitude, because everything before the final atan2 is exact): magnetic heading <=
 * 1.20560081 LSB = 0.00662256306 deg (1.04644344 LSB atan2 incl. truncation to 16 bits,
 * 0.159157372 LSB square root); true heading <= 0.00686670368 deg (declination rounding
 * 0.0444444444 LSB); pitch and roll <= 1.04645316 LSB = 0.00574833887 deg. Spec
 * targets: tilt <= 60 deg: target 0.05 deg, proven 0.00662256306 deg; tilt <= 85 deg:
 * target 0.2 deg, proven 0.00662256306 deg. Near the undefined cases the heading is
 * exact arithmetic on noisy inputs: sensor noise, not this code, limits it there.
 *
 * State: one static variable, the declination (lc_heading_declination() reads it; a
 * 16-bit store, so set it from one context only); otherwise reentrant. Divisions only
 * inside lc_atan2_32 and, for a target with a hardware divide, lc_sqrt_round32
 * (lc_fixed.h says which square root this library has).
 */
#ifndef LC_HEADING_H
#define LC_HEADING_H

#include <stdint.h>

#define LC_HEADING_OK 0u
#define LC_HEADING_NO_GRAVITY 1u
#define LC_HEADING_NO_FIELD 2u
#define LC_HEADING_FIELD_VERTICAL 3u
#define LC_HEADING_AXIS_VERTICAL 4u

typedef struct {
    uint16_t magnetic;
    uint16_t true_heading;
    int16_t pitch;
    int16_t roll;
    uint8_t status;
} lc_heading_t;

/* Heading, pitch and roll of one magnetometer/accelerometer sample; returns out->status. */
uint8_t lc_heading(const int16_t mag[3], const int16_t acc[3], lc_heading_t *out);

/* out[i] = heading of (mag[3i..3i+2], acc[3i..3i+2]) for i < count (xyz triples). */
void lc_heading_process(const int16_t *mag, const int16_t *acc, lc_heading_t *out, uint32_t count);

/* Replace the declination true_heading adds (binary angle, east positive; the spec's is
   -182). Affects every later lc_heading() and compass step. */
void lc_heading_set_declination(int16_t declination);

/* The declination in use (binary angle, east positive). */
int16_t lc_heading_declination(void);

#endif /* LC_HEADING_H */
