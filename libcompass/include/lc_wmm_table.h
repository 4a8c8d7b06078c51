/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_wmm_table: the World Magnetic Model's declination, inclination and total intensity
 * anywhere between latitudes -60 and 75 deg, from a table interpolated bilinearly in
 * integers (no floating point, no trigonometry). Typical use: once a GNSS fix is known,
 * lc_wmm_table_lookup() -> lc_heading_set_declination(out.declination), and the
 * inclination (and the intensity ratio to the calibration site) as the disturbance
 * check's reference.
 *
 * Model: WMM-2025 (coefficients released 11/13/2024, life span 2025 .. 2030), evaluated
 * with pygeomag 1.1.0's coefficient file at 0 km on 2027-01-01 (epoch of the table,
 * decimal year 2027.0000).
 *
 * Validity: 2026-04-02 .. 2027-10-01: on these dates (checked every month of the life
 * span) the WMM declination at every node and cell centre outside the caution zone (H <
 * 6000 nT) stays within 0.5 deg of its value at the table date, so the errors below
 * grow by at most that much. Regenerate the library (a later [wmm_table] date) before
 * the end of it.
 *
 * Size: 28 x 72 nodes every 5 deg (declination, inclination: int16 binary angles;
 * intensity: uint16 in 2 nT) and one uint8 per cell (its error, 0.05 deg units): 14040
 * bytes of const data. Polar caps (not in the table, status OUTSIDE): south of -60 deg
 * and north of 75 deg.
 *
 * Measured error against the full WMM on the table date (this lookup, bit-exact model,
 * at 279936 points: 144 in every cell, evenly spaced with its edges and corners):
 * declination <= 5.257 deg over all cells (worst at -57.73 deg, 125.00 deg), 2.804 deg
 * outside the WMM caution zone; inclination <= 0.356 deg; total intensity <= 146 nT.
 * Declination by latitude band:
 *
 *   latitude -60 .. -45 deg: 5.257 deg
 *   latitude -45 .. -30 deg: 0.446 deg
 *   latitude -30 .. -15 deg: 0.335 deg
 *   latitude -15 .. 0 deg: 0.298 deg
 *   latitude 0 .. 15 deg: 0.123 deg
 *   latitude 15 .. 30 deg: 0.097 deg
 *   latitude 30 .. 45 deg: 0.105 deg
 *   latitude 45 .. 60 deg: 0.149 deg
 *   latitude 60 .. 75 deg: 1.034 deg
 *
 * So every cell between -40 and 65 deg latitude has a stated error <= 0.5 deg.
 * out->error_cdeg is the looked-up cell's stated error: its measured worst times 1.25
 * (between the check points the error may rise a little), rounded up to 0.05 deg, at
 * most 6.60 deg: use it to decide whether the table is good enough where the device is.
 *
 * Inputs: latitude_e7, longitude_e7 in degrees * 1e7 (e.g. a u-blox NAV-PVT lat/lon);
 * positions are truncated to 0.001 deg. Both ends of the longitude range are the same
 * meridian.
 *
 * Arithmetic: millidegrees by one 32-bit division each; weights in Q14 (steps of
 * 1/16384 of a cell); corner differences (declination wrapped to +-180 deg) times
 * weights in int32 (<= 2^30), the second stage in int64 (<= 2^44), rounded by 2^28. No
 * 64-bit division. Declination and inclination as binary angles: 1 LSB = 0.00549316406
 * deg.
 *
 * No state; reentrant.
 */
#ifndef LC_WMM_TABLE_H
#define LC_WMM_TABLE_H

#include <stdint.h>

#define LC_WMM_TABLE_ROWS 28u
#define LC_WMM_TABLE_COLS 72u
#define LC_WMM_TABLE_SPACING_MDEG 5000u
#define LC_WMM_TABLE_SOUTH_MDEG (-60000)
#define LC_WMM_TABLE_NORTH_MDEG 75000
/* The validity interval (2026-04-02 .. 2027-10-01) in decimal years x 1000; the table date is
   2027000 (2027-01-01). */
#define LC_WMM_TABLE_VALID_FROM_MILLIYEARS 2026250u
#define LC_WMM_TABLE_VALID_UNTIL_MILLIYEARS 2027750u

/* Status codes of lc_wmm_table_lookup. */
#define LC_WMM_TABLE_OK 0u
#define LC_WMM_TABLE_OUTSIDE 1u   /* polar cap or input out of range: outputs 0 */

typedef struct {
    int16_t declination;   /* binary angle, east positive (65536 = 360 deg) */
    int16_t inclination;   /* binary angle, down positive */
    uint32_t field_nt;     /* total intensity, nT */
    uint16_t error_cdeg;   /* the cell's measured worst declination error, 0.01 deg */
    uint8_t status;        /* as returned */
} lc_wmm_table_t;

/* The field at latitude and longitude given in degrees * 1e7 (north and east positive, as
   GNSS receivers report them): latitude in [-90, 90] deg, longitude in [-180, 180] deg. */
uint8_t lc_wmm_table_lookup(int32_t latitude_e7, int32_t longitude_e7, lc_wmm_table_t *out);

/* out[i] = lookup(latitude_e7[i], longitude_e7[i]) for i < count. */
void lc_wmm_table_process(const int32_t *latitude_e7, const int32_t *longitude_e7, lc_wmm_table_t *out, uint32_t count);

/* 1 when the date (decimal year x 1000, e.g. 2026500 for mid-2026) lies in the table's
   validity interval, else 0. */
uint8_t lc_wmm_table_valid_on(uint32_t milliyears);

#endif /* LC_WMM_TABLE_H */
