/* Eva driver for lc_frame: every struct content (any_params: every field any value of
   its type, sealed or not) through the check of every kind value, the alignment in
   either sensor's axes (into a separate struct and in place), and the identity test. */
#include "__fc_builtin.h"
#include "any_params.h"
#include "lc_frame.h"

int main(void)
{
    lc_cal_params_t p;
    lc_cal_params_t out;
    volatile uint32_t sink;
    uint8_t kind;
    any_params(&p);
    kind = Frama_C_unsigned_char_interval(0u, 255u);
    sink = lc_frame_check(&p, kind);
    sink = lc_frame_check(&p, LC_FRAME_ACCEL);
    sink = lc_frame_check(&p, LC_FRAME_ALIGNMENT);
    sink = lc_frame_is_identity(&p);
    lc_frame_alignment_sensor(&p, Frama_C_unsigned_char_interval(0u, 255u), &out);
    lc_frame_alignment_sensor(&p, LC_FRAME_MAG, &out);
    lc_frame_alignment_sensor(&p, LC_FRAME_ACCEL, &p);
    sink = lc_frame_is_identity(&out);
    (void)sink;
    return 0;
}
