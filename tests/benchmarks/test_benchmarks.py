"""The Cortex-M benchmark (benchmarks/): the timing model on hand-counted snippets, and
the quick subset against the committed benchmarks/results.json (> 2 % more instructions
fails).

Every snippet is assembled with arm-none-eabi-gcc (the `snippet` fixture, conftest.py),
run in the same emulator as the kernels and priced by benchmarks/timing_model.py; the
expected figures are counted by hand from the rules (R1..R15, see the module docstring), written out in each case.
Every call also pays the caller's BL (R15): 1 instruction, 1 + P = 2 cycles for a
word-aligned entry.

Missing tools (arm-none-eabi-gcc + newlib, unicorn/capstone/pyelftools): skip locally,
fail under CI=true.
"""
from __future__ import annotations

import subprocess
import sys

import pytest

from tests.helpers import ctools

from benchmarks import emulator, timing_model as tm

from .conftest import require_tools

REPO = ctools.REPO

CALL = 2          # R15: the caller's BL to a word-aligned 16-bit entry (1 + P, P = 1)


M3, M4 = "cortex-m3", "cortex-m4"
BOTH = (M3, M4)


@pytest.mark.parametrize("core", BOTH)
def test_back_to_back_loads_pipeline(snippet, core):
    # ldr 2, ldr 1 (pipelined), ldr 1 (pipelined): N loads = N + 1 (R6); bx lr 1 + P(2) (R12)
    r = snippet("ldr r1, [r0]\nldr r2, [r0, #4]\nldr r3, [r0, #8]\nbx lr", core, emulator.RAM_BASE)
    assert r.cost.instructions == 4 + 1
    assert (r.cost.lo, r.cost.hi) == (4 + 3 + CALL, 4 + 3 + CALL)


@pytest.mark.parametrize("core", BOTH)
def test_load_whose_address_is_the_previous_load_does_not_pipeline(snippet, core):
    # ldr r1,[r0] 2; ldr r2,[r0,r1] 2 (its index is the previous destination, R6); bx 3
    # (RAM is zero, so r1 = 0 and the second address is valid)
    r = snippet("ldr r1, [r0]\nldr r2, [r0, r1]\nbx lr", core, emulator.RAM_BASE)
    assert r.cost.hi == 2 + 2 + 3 + CALL


@pytest.mark.parametrize("core", BOTH)
def test_address_generation_stall_after_data_processing(snippet, core):
    # adds 1; ldr 2 + 1 (R8: r0 written by the adds); bx 3
    r = snippet("adds r0, #4\nldr r1, [r0]\nbx lr", core, emulator.RAM_BASE)
    assert r.cost.hi == 1 + 3 + 3 + CALL
    assert r.cost.by_rule["R8"] == (1, 1)


@pytest.mark.parametrize("core", BOTH)
def test_store_after_load_and_writeback_load(snippet, core):
    # ldr 2; str 1 (R7); ldrh with post-increment 2 (R6: base update, not pipelined even
    # after... a store: nothing pipelines after a store anyway); ldrh 1 (pipelined after a
    # load, its base r0 was updated by that load -> not pipelined: 2); bx 3
    r = snippet("ldr r1, [r0]\nstr r1, [r0, #4]\nldrh r2, [r0], #2\nldrh r3, [r0]\nbx lr",
                core, emulator.RAM_BASE)
    assert r.cost.hi == 2 + 1 + 2 + 2 + 3 + CALL


@pytest.mark.parametrize("core,mla", [(M3, 2), (M4, 1)])
def test_mul_and_mla(snippet, core, mla):
    # mul 1 both cores; mla 2 on M3, 1 on M4 (R2); bx 3
    r = snippet("mul r0, r1, r0\nmla r0, r1, r2, r0\nbx lr", core, 1, 2, 3)
    assert r.cost.hi == 1 + mla + 3 + CALL
    assert r.ret == (1 * 2) + 2 * 3


@pytest.mark.parametrize("core,lo,hi", [(M3, 3 + 4, 5 + 7), (M4, 2, 2)])
def test_long_multiplies_keep_the_m3_range(snippet, core, lo, hi):
    # smull 3..5 and smlal 4..7 on M3, 1 each on M4 (R3); bx 3
    r = snippet("smull r2, r3, r0, r1\nsmlal r2, r3, r0, r1\nbx lr", core, 7, 9)
    assert (r.cost.lo, r.cost.hi) == (lo + 3 + CALL, hi + 3 + CALL)


@pytest.mark.parametrize("core", BOTH)
def test_divide_range(snippet, core):
    # sdiv 2..12 (R4); bx 3
    r = snippet("sdiv r0, r0, r1\nbx lr", core, 100, 7)
    assert r.ret == 14
    assert (r.cost.lo, r.cost.hi) == (2 + 3 + CALL, 12 + 3 + CALL)


@pytest.mark.parametrize("core", BOTH)
@pytest.mark.parametrize("r0,ret", [(0, 1), (5, 2)])
def test_it_block_condition_failed_costs_one(snippet, core, r0, ret):
    # cmp 1; ite 1 (R14); the passing mov 1, the failing one 1 and still counted; bx 3
    r = snippet("cmp r0, #0\nite eq\nmoveq r0, #1\nmovne r0, #2\nbx lr", core, r0)
    assert r.ret == ret
    assert r.cost.instructions == 5 + 1
    assert r.cost.hi == 1 + 1 + 1 + 1 + 3 + CALL
    assert r.cost.by_rule["R14"] == (2, 2)


@pytest.mark.parametrize("core", BOTH)
def test_branch_taken_and_not_taken(snippet, core):
    body = "cmp r0, #0\nbeq 1f\nnop\n1:\nbx lr"
    taken = snippet(body, core, 0)        # cmp 1, beq taken 1 + P(1), bx 3
    fall = snippet(body, core, 1)         # cmp 1, beq not taken 1, nop 1, bx 3
    assert (taken.cost.instructions, taken.cost.hi) == (3 + 1, 1 + 2 + 3 + CALL)
    assert (fall.cost.instructions, fall.cost.hi) == (4 + 1, 1 + 1 + 1 + 3 + CALL)


@pytest.mark.parametrize("core", BOTH)
def test_branch_to_a_wide_instruction_at_a_halfword_address(snippet, core):
    # b.n 1 + P with P = 1 + 1 (wide target at address % 4 == 2, R12); 2 nops skipped
    aligned = snippet("b.n 1f\nnop\n1:\nadd.w r0, r0, #1\nbx lr", core, 1)
    misaligned = snippet("b.n 1f\nnop\nnop\n1:\nadd.w r0, r0, #1\nbx lr", core, 1)
    assert aligned.cost.hi == 2 + 1 + 3 + CALL
    assert misaligned.cost.hi == 3 + 1 + 3 + CALL


@pytest.mark.parametrize("core", BOTH)
def test_push_pop_pc(snippet, core):
    # push {r4, lr} 1 + 2; pop {r4, pc} 1 + 2 + P(3) (R10, R11)
    r = snippet("push {r4, lr}\npop {r4, pc}", core)
    assert r.cost.hi == 3 + 6 + CALL


def test_dsp_instruction_single_cycle_on_m4(snippet):
    # smlad 1 on M4 (R5); bx 3
    r = snippet("smlad r0, r1, r2, r0\nbx lr", M4, 10, (3 << 16) | 2, (5 << 16) | 4)
    assert r.ret == 10 + 3 * 5 + 2 * 4
    assert r.cost.hi == 1 + 3 + CALL


def test_dsp_instruction_rejected_on_m3():
    ins = tm.Insn(address=0, size=4, name="smlad", text="smlad r0, r1, r2, r0")
    with pytest.raises(tm.ModelError):
        tm.price("cortex-m3", [tm.Event(ins)])
    assert tm.price("cortex-m4", [tm.Event(ins)]).hi == 1


def test_unknown_instruction_is_an_error():
    with pytest.raises(tm.ModelError):
        tm.price("cortex-m3", [tm.Event(tm.Insn(address=0, size=4, name="vadd"))])


def test_quick_benchmark_against_committed_results():
    """`python benchmarks/run.py --check`: the quick subset (M3/M4 -O2: FIR, IIR, the
    proposed M4 FIR, CMSIS counterparts, atan2) must not need > 2 % more instructions
    than benchmarks/results.json, and every emulated output must equal the host build."""
    require_tools()
    proc = subprocess.run([sys.executable, str(REPO / "benchmarks" / "run.py"), "--check"],
                          capture_output=True, text=True, cwd=REPO, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 regression(s)" in proc.stdout
