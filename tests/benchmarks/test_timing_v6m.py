"""The Cortex-M0+ (ARMv6-M) timing model, rules V1..V7 of benchmarks/timing_model.py, on
hand-counted snippets assembled with -mcpu=cortex-m0plus and run in the benchmark's
emulator (Unicorn's Cortex-M0 model). Every call pays the caller's BL (V7): 1
instruction, 3 cycles. The figures are counted from ARM DDI 0484C Table 3.1, written out
in each case."""
from __future__ import annotations

import pytest

from benchmarks import emulator, timing_model as tm

from .conftest import assemble, require_tools

M0P = "cortex-m0plus"
CALL = 3          # V7: the caller's BL


def test_loads_do_not_pipeline(snippet):
    # three ldr, 2 each (V3); bx lr 2 (V5)
    r = snippet("ldr r1, [r0]\nldr r2, [r0, #4]\nldr r3, [r0, #8]\nbx lr", M0P, emulator.RAM_BASE)
    assert r.cost.instructions == 4 + 1
    assert (r.cost.lo, r.cost.hi) == (2 + 2 + 2 + 2 + CALL,) * 2


def test_stores_take_two(snippet):
    # str, strh, strb 2 each (V3); bx 2
    r = snippet("str r1, [r0]\nstrh r1, [r0, #4]\nstrb r1, [r0, #6]\nbx lr", M0P, emulator.RAM_BASE, 5)
    assert r.cost.hi == 2 + 2 + 2 + 2 + CALL
    assert r.cost.by_rule["V3"] == (6, 6)


def test_data_processing_and_muls(snippet):
    # movs 1, adds 1, lsls 1 (V1); muls 1 (V2, fast multiplier); bx 2
    r = snippet("movs r2, #3\nadds r0, r0, r2\nlsls r0, r0, #2\nmuls r0, r1, r0\nbx lr", M0P, 4, 5)
    assert r.ret == ((4 + 3) << 2) * 5
    assert r.cost.hi == 1 + 1 + 1 + 1 + 2 + CALL
    assert r.cost.by_rule["V2"] == (1, 1)


def test_conditional_branch_taken_and_not_taken(snippet):
    body = "cmp r0, #0\nbeq 1f\nnop\nnop\n1:\nbx lr"
    taken = snippet(body, M0P, 0)        # cmp 1, beq taken 2, bx 2
    fall = snippet(body, M0P, 1)         # cmp 1, beq not taken 1, nop 1, nop 1, bx 2
    assert (taken.cost.instructions, taken.cost.hi) == (3 + 1, 1 + 2 + 2 + CALL)
    assert (fall.cost.instructions, fall.cost.hi) == (5 + 1, 1 + 1 + 1 + 1 + 2 + CALL)


def test_unconditional_branch_and_bl(snippet):
    # push {lr} 1 + 1; b 2; bl 3; (g:) bx 2; pop {pc} 3 + 1 (V4, V5)
    r = snippet("push {lr}\nb 1f\nnop\n1:\nbl 2f\npop {pc}\n2:\nbx lr", M0P)
    assert r.cost.instructions == 5 + 1
    assert r.cost.hi == 2 + 2 + 3 + 2 + 4 + CALL


def test_multiple_transfers(snippet):
    # ldm r0!, {r1, r2, r3} 1 + 3; stm r0!, {r1, r2} 1 + 2 (V4); push {r4, lr} 1 + 2;
    # pop {r4, pc} 3 + 2
    r = snippet("ldm r0!, {r1, r2, r3}\nstm r0!, {r1, r2}\npush {r4, lr}\npop {r4, pc}", M0P,
                emulator.RAM_BASE)
    assert r.cost.hi == 4 + 3 + 3 + 5 + CALL


def test_no_range_on_the_m0plus(snippet):
    """One figure per instruction: the model's best and worst case agree."""
    r = snippet("muls r0, r1, r0\nldr r1, [r2]\nbx lr", M0P, 3, 4, emulator.RAM_BASE)
    assert r.cost.lo == r.cost.hi


@pytest.mark.parametrize("name,size", [("udiv", 4), ("mla", 4), ("smull", 4), ("cbz", 2), ("it", 2),
                                       ("ldrd", 4), ("add", 4)])
def test_armv7m_instructions_are_rejected(name, size):
    with pytest.raises(tm.ModelError, match="ARMv6-M"):
        tm.price(M0P, [tm.Event(tm.Insn(address=0, size=size, name=name))])


def test_unicorn_m0_runs_udiv_so_the_model_must_reject_it(tmp_path):
    """Unicorn's Cortex-M0 executes an ARMv7-M UDIV (no undefined-instruction fault): the
    emulator alone does not prove a trace is ARMv6-M code; the model's check does."""
    require_tools()
    machine = emulator.Machine(assemble(tmp_path, "udiv", "udiv r0, r0, r1\nbx lr", "cortex-m3"), M0P)
    assert machine.call("f", 100, 7, count=False).ret == 14
    with pytest.raises(tm.ModelError, match="udiv"):
        machine.call("f", 100, 7)
