/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_setreset: set/reset of AMR bridges (HMC1021/1022 and the like). An AMR bridge
 * reads offset + field after a set pulse on its strap and offset - field after a reset
 * pulse (the pulse flips the film's magnetisation, so the sign of the sensitivity, not
 * the offset): from one reading of each, field = (set - reset) / 2 and offset = (set +
 * reset) / 2. A running estimate of the offset lets the firmware pulse every N samples
 * and correct the samples read in between.
 *
 * Sign convention: the set reading is the one whose sign is the sensor axis [heading]
 * mag_axes was written for (set = +field + offset). A strap driver wired the other way
 * round negates every field (heading 180 deg off): swap the two arguments. Bench check:
 * +x pointing north, level: after a set pulse x reads above the offset.
 *
 * Inputs: int16_t bridge readings in counts, any value, per axis x, y, z in sensor axes
 * (all three straps pulsed together); the outputs are the magnetometer's raw sensor-
 * axis field, the first stage of the frames (docs/frames.md): sensor axes -> per-sensor
 * calibration -> axis map and mounting rotation -> body frame -> heading.
 *
 * lc_setreset_split: field = trunc((set - reset) / 2) (C division, toward zero), offset
 * = set - field. Exact integer arithmetic: field + offset == set, |field - (set -
 * reset)/2| <= 1/2 and |offset - (set + reset)/2| <= 1/2 (both 0 when set - reset is
 * even), offset lies between set and reset, both always fit int16_t.
 *
 * lc_setreset_update: the first pair sets the estimate to its offset, every later one
 * moves it by 2^-k of the difference, k = 2 (spec estimate_shift): estimate +=
 * round_shift(pair - estimate, k) in Q14 counts, pair = (set + reset) 2^13 exact.
 * Scaling and overflow: the estimate stays between the smallest and the largest pair
 * offset seen (|pair|, |estimate| <= 2^29, differences <= 2^30: int32_t throughout).
 * Rounding: |estimate - exact exponential average| <= 0.000122070312 counts. Noise: the
 * estimate's variance is 0.142857143 x the pair offset's (a pair offset's is half a
 * reading's). Tracking: an offset moving by at most D counts from one pair to the next
 * is followed within D (2^k - 1) at a pulse and D 2^k up to the next pulse; for the
 * spec's 6.5536 counts/s and a pair every 5 samples at 200 Hz, D = 0.16384 counts:
 * within 0.65536 counts.
 *
 * lc_setreset_correct: a sample read after the last pulse, polarity (its bit 0)
 * LC_SETRESET_SET (field = raw - estimate) or LC_SETRESET_RESET (field = estimate -
 * raw): raw 2^14 - estimate (|.| <= 2^30), rounded to counts (half up) and saturated to
 * int16_t. Error against the true field, no noise: <= 1/2 + 0.000122070312 + 0.65536 =
 * 1.15548207 counts. Before the first pair the estimate is 0.
 *
 * State: lc_setreset_state_t (16 bytes), lc_setreset_init() first. A corrupted estimate
 * (outside +-2^29) restarts from the next pair and is clamped by lc_setreset_correct
 * and lc_setreset_offset: defined for every state. No division except the exact halving
 * of split.
 */
#ifndef LC_SETRESET_H
#define LC_SETRESET_H

#include <stdint.h>

/* Polarity of a reading (bit 0; the other bits are ignored): after a set pulse (+field +
   offset) or a reset pulse (-field + offset). */
#define LC_SETRESET_SET 0u
#define LC_SETRESET_RESET 1u

/* The running estimate's format: counts in Q14. */
#define LC_SETRESET_FRAC_BITS 14u
/* The running estimate's shift k (spec estimate_shift): each pair moves it by 2^-k. */
#define LC_SETRESET_SHIFT 2u

typedef struct {
    int32_t offset[3];     /* running offset estimate per axis, counts in Q14 */
    uint32_t pairs;        /* pulse pairs seen (saturating); 0: no estimate yet */
} lc_setreset_state_t;

/* field = trunc((set - reset) / 2), offset = set - field (so field + offset = set). */
void lc_setreset_split(const int16_t set[3], const int16_t reset[3], int16_t field[3], int16_t offset[3]);

/* No estimate yet: offset 0, pairs 0. */
void lc_setreset_init(lc_setreset_state_t *state);

/* One pulse pair: updates the running offset estimate; field[] = the pair's field (split). */
void lc_setreset_update(lc_setreset_state_t *state, const int16_t set[3], const int16_t reset[3],
                        int16_t field[3]);

/* The running offset estimate, rounded to counts. */
void lc_setreset_offset(const lc_setreset_state_t *state, int16_t offset[3]);

/* A sample read after the last pulse: field = raw - offset (polarity LC_SETRESET_SET) or
   offset - raw (LC_SETRESET_RESET), rounded, saturated. raw and field may be the same array. */
void lc_setreset_correct(const lc_setreset_state_t *state, const int16_t raw[3], uint8_t polarity,
                         int16_t field[3]);

#endif /* LC_SETRESET_H */
