/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_disturbance: magnetic disturbance detection. Is the field the magnetometer sees
 * the Earth's? A magnet, a motor or a steel desk changes the field's magnitude |B| and
 * its inclination (the angle of the field below the horizontal plane, which the
 * accelerometer's gravity gives); a heading computed from such a field is wrong
 * whatever its status.
 *
 * Per sample: |B| = round(sqrt(|mag|^2)), |a| = round(sqrt(|accel|^2)), inclination =
 * atan2(m . d, |m x d|) (m the field, d = -accel the down vector, both in body axes:
 * magnetometer +x, +y, +z, accelerometer +x, +y, +z). Against the reference (|B0|,
 * |a0|, I0): the deviations |B| - |B0| and, while the accelerometer measures gravity
 * (||a| - |a0|| <= 0.1 |a0|) and I0 is known, I - I0; each smoothed by a one-pole
 * average over 2^1 = 2 samples (0.100 s at 20 Hz). A sample is bad when a smoothed
 * deviation exceeds its tolerance (|B|: 0.035 |B0|, inclination: 2 deg = 364 LSB), good
 * when both are within 0.6 of them (0.021 |B0|, 218 LSB; an unjudged inclination is not
 * good). DISTURBED after 2 bad samples in a row (0.100 s), until 10 good samples in a
 * row (0.500 s).
 *
 * Reference at init: |B0| = 8192 counts (the calibrated field's radius), |a0| = 8192
 * counts, I0 = unknown: the inclination check is off until set or learned.
 * lc_disturbance_set_reference() replaces it (e.g. from lc_wmm_table_lookup's
 * inclination and intensity); lc_disturbance_learn(n) measures it: the means of the
 * next n samples with non-zero vectors (do it during the calibration turn, after the
 * calibration is in use).
 *
 * Flags (out->flags, the return value):
 *   LC_DISTURBANCE_DISTURBED (0x01): a disturbance is going on (after the minimum duration; ends after the release time)
 *   LC_DISTURBANCE_FIELD (0x02): this sample: the smoothed |B| deviation is beyond field_tolerance
 *   LC_DISTURBANCE_INCLINATION (0x04): this sample: the smoothed inclination deviation is beyond inclination_tolerance
 *   LC_DISTURBANCE_UNSTEADY (0x08): this sample: |accelerometer| is off the gravity reference, the inclination is not judged
 *   LC_DISTURBANCE_NO_INCLINATION (0x10): no inclination reference (unknown until set or learned): only |B| is checked
 *   LC_DISTURBANCE_LEARNING (0x20): a reference is being learned: the means replace the reference when done
 *
 * Arithmetic: every intermediate proven in range (manifest.json "ranges"): squares of
 * int16 components <= 2^30 and their sums < 2^32 (uint32); dot and cross products exact
 * (int32 products, int64 sums), then truncated together to 15 bits for the angle;
 * averages clamped to +-2^16 2^1; threshold products < 2^32; learning sums of at most
 * 65535 samples. |B| and |a| are exact to 1/2 count; the inclination is within 2.285
 * LSB = 0.0126 deg of the float64 angle whenever max(|m . d|, |m x d|) >= 2^14 (e.g.
 * both vectors >= 128 counts). A corrupted state still gives defined behaviour
 * (averages clamped, counters saturating, a learning out of range ends).
 *
 * State: lc_disturbance_state_t. Call lc_disturbance_init() first.
 */
#ifndef LC_DISTURBANCE_H
#define LC_DISTURBANCE_H

#include <stdint.h>

/* Flags (lc_disturbance_t.flags and the return value of lc_disturbance_update). */
#define LC_DISTURBANCE_DISTURBED 0x01u
#define LC_DISTURBANCE_FIELD 0x02u
#define LC_DISTURBANCE_INCLINATION 0x04u
#define LC_DISTURBANCE_UNSTEADY 0x08u
#define LC_DISTURBANCE_NO_INCLINATION 0x10u
#define LC_DISTURBANCE_LEARNING 0x20u

/* Design constants (from the spec and sampling.rate_hz). */
#define LC_DISTURBANCE_SHIFT 1u   /* one-pole average over 2^shift samples */
#define LC_DISTURBANCE_ENTER_SAMPLES 2u
#define LC_DISTURBANCE_RELEASE_SAMPLES 10u
#define LC_DISTURBANCE_HOLD_SAMPLES 200u     /* the compass step's hold (0 = never) */
#define LC_DISTURBANCE_INCLINATION_UNKNOWN (-32768)      /* any reference outside +-16384 */

typedef struct {
    uint16_t field_ref;          /* reference |B|, counts */
    uint16_t gravity_ref;        /* reference |a|, counts */
    int16_t inclination_ref;     /* reference inclination, binary angle; unknown outside +-16384 */
    uint32_t field_enter;        /* thresholds: counts * 2^shift */
    uint32_t field_release;
    uint32_t gravity_tolerance;  /* counts */
    int32_t field_avg;           /* smoothed (|B| - reference) * 2^shift */
    int32_t incl_avg;            /* smoothed (inclination - reference) * 2^shift */
    uint32_t enter_count;
    uint32_t release_count;
    uint8_t started;
    uint8_t incl_started;
    uint8_t disturbed;
    uint32_t learn_left;         /* learning: samples still to take, 0 = not learning */
    uint32_t learn_count;
    uint32_t learn_field;
    uint32_t learn_gravity;
    int32_t learn_incl;
} lc_disturbance_state_t;

typedef struct {
    uint16_t field;                  /* |mag|, counts */
    uint16_t gravity;                /* |accel|, counts */
    int16_t inclination;             /* binary angle (16384 = 90 deg), down positive; 0 if a vector is 0 */
    int32_t field_deviation;         /* smoothed |mag| - reference, counts */
    int32_t inclination_deviation;   /* smoothed inclination - reference, binary angle; 0 until judged */
    uint8_t flags;                   /* LC_DISTURBANCE_* */
} lc_disturbance_t;

/* The spec's reference (8192 counts, 8192 counts, inclination unknown), no disturbance. */
void lc_disturbance_init(lc_disturbance_state_t *state);

/* A new reference: |B| and |a| in counts, the inclination as a binary angle (down positive;
   LC_DISTURBANCE_INCLINATION_UNKNOWN turns the inclination check off). Restarts the detector. */
void lc_disturbance_set_reference(lc_disturbance_state_t *state, uint16_t field, uint16_t gravity, int16_t inclination);

/* Learn the reference: the means of the next `samples` updates with non-zero vectors
   replace it (0 cancels a learning in progress). */
void lc_disturbance_learn(lc_disturbance_state_t *state, uint16_t samples);

/* One sample: mag calibrated, accel filtered, both int16 in sensor axes; returns out->flags. */
uint8_t lc_disturbance_update(lc_disturbance_state_t *state, const int16_t mag[3], const int16_t accel[3], lc_disturbance_t *out);

/* count samples: mag and accel hold xyz triples, out one result per sample. */
void lc_disturbance_process(lc_disturbance_state_t *state, const int16_t *mag, const int16_t *accel, lc_disturbance_t *out, uint32_t count);

#endif /* LC_DISTURBANCE_H */
