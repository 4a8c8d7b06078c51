/* RV32 reset: stack, global pointer, copy .data from its load address, zero .bss,
   main, then stop QEMU through probe_finish. */
    .section .text.start
    .globl _start
_start:
    la sp, __stack_top
    .option push
    .option norelax
    la gp, __global_pointer$
    .option pop
    la t0, __data_start
    la t1, __data_end
    la t2, __data_load
4:  bgeu t0, t1, 5f
    lw a1, 0(t2)
    sw a1, 0(t0)
    addi t0, t0, 4
    addi t2, t2, 4
    j 4b
5:  la t0, __bss_start
    la t1, __bss_end
1:  bgeu t0, t1, 2f
    sw zero, 0(t0)
    addi t0, t0, 4
    j 1b
2:  call main
    call probe_finish
3:  j 3b
