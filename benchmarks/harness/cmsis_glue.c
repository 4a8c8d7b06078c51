/* Sizes of the CMSIS-DSP instance structs, read back from the image by the benchmark
   (RAM state bytes = instance + state buffer).  Our own code. */
#include <stdint.h>
#include "arm_math.h"

const uint32_t lcb_sizeof_arm_fir_instance_q15 = sizeof(arm_fir_instance_q15);
const uint32_t lcb_sizeof_arm_biquad_casd_df1_inst_q15 = sizeof(arm_biquad_casd_df1_inst_q15);
const uint32_t lcb_sizeof_arm_biquad_casd_df1_inst_q31 = sizeof(arm_biquad_casd_df1_inst_q31);
const uint32_t lcb_sizeof_arm_biquad_cas_df1_32x64_ins_q31 = sizeof(arm_biquad_cas_df1_32x64_ins_q31);
