"""The spec's [target] table (design/schema.py, design/spec.py) and what it resolves to
(design/target.py): each core's facts, "auto", overrides, budgets, the errors."""
from __future__ import annotations

import pytest

from compassgen.design.spec import SpecError, parse_spec, spec_to_dict
from compassgen.design.spec_templates import THESIS
from compassgen.design.target import design_target

BASE = {"library": {"prefix": "lc"}, "sampling": {"rate_hz": 200.0}, "atan2": {}}


def target(**table):
    return parse_spec({**BASE, "target": table}).target


def test_no_target_table_is_the_generic_core():
    spec = parse_spec(BASE)
    assert spec.target is None and "target" not in spec_to_dict(spec)
    t = design_target(spec.target)
    assert (t.core.name, t.int_bits, t.sqrt, t.c_standard, t.on_device_fit) == ("generic", 32, "newton", "c99", True)
    assert t.flash_bytes is None and t.ram_bytes is None


def test_the_thesis_template_is_the_stm32f103rc():
    t = design_target(parse_spec(THESIS.values).target)
    assert t.core.name == "cortex-m3"
    assert (t.flash_bytes, t.ram_bytes) == (256 * 1024, 48 * 1024)
    assert (t.int_bits, t.hardware_divide, t.long_multiply) == (32, True, True)
    assert t.sqrt == "newton" and t.c_standard == "c99" and t.on_device_fit


# The architecture manuals' facts: ARMv6-M and RV32E without M have no divide instruction
# and no 32x32->64 multiply; ARMv8-M Baseline (M23) divides but has no long multiply; AVR
# and MSP430 have a 16-bit int and neither.
@pytest.mark.parametrize("core,int_bits,divide,long_multiply", [
    ("cortex-m0", 32, False, False), ("cortex-m0plus", 32, False, False), ("cortex-m23", 32, True, False),
    ("cortex-m3", 32, True, True), ("cortex-m4", 32, True, True), ("cortex-m7", 32, True, True),
    ("cortex-m33", 32, True, True), ("rv32imc", 32, True, True), ("rv32ec", 32, False, False),
    ("avr", 16, False, False), ("msp430", 16, False, False)])
def test_auto_takes_the_cores_facts(core, int_bits, divide, long_multiply):
    t = design_target(target(core=core))
    assert (t.int_bits, t.hardware_divide, t.long_multiply) == (int_bits, divide, long_multiply)
    assert t.sqrt == ("newton" if divide else "bitwise")
    assert t.c_standard == ("gnu99" if core == "avr" else "c99")


def test_an_explicit_divide_overrides_the_core():
    """RP2040: a Cortex-M0+ whose SDK routes the division helper to the SIO divider."""
    t = design_target(target(core="cortex-m0plus", hardware_divide=True))
    assert t.hardware_divide and t.sqrt == "newton"
    assert design_target(target(core="cortex-m3", hardware_divide=False)).sqrt == "bitwise"


def test_budgets_and_the_fit_option():
    t = design_target(target(core="avr", flash_bytes=32768, ram_bytes=2048, on_device_fit=False))
    assert (t.flash_bytes, t.ram_bytes, t.on_device_fit) == (32768, 2048, False)
    entry = t.as_dict()
    assert entry["core"] == "avr" and entry["int_bits"] == 16 and entry["on_device_fit"] is False
    assert entry["choices"]["sqrt"]["method"] == "bitwise" and entry["choices"]["c_standard"]["value"] == "gnu99"


@pytest.mark.parametrize("table", [{}, {"core": "avr", "int_bits": 16}, {"core": "rv32ec", "flash_bytes": 16384},
                                   {"hardware_divide": False, "long_multiply": True, "on_device_fit": False}])
def test_round_trip(table):
    spec = parse_spec({**BASE, "target": table})
    assert parse_spec(spec_to_dict(spec)) == spec


@pytest.mark.parametrize("table,field,words", [
    ({"core": "m3"}, "target.core", "not supported"),
    ({"core": "avr", "int_bits": 32}, "target.int_bits", "16 bits"),
    ({"core": "cortex-m3", "int_bits": 16}, "target.int_bits", "32 bits"),
    ({"int_bits": 24}, "target.int_bits", "16 or 32"),
    ({"int_bits": 8}, "target.int_bits", "from 16 to 32"),
    ({"hardware_divide": "yes"}, "target.hardware_divide", "true or false"),
    ({"on_device_fit": 1}, "target.on_device_fit", "true or false"),
    ({"on_device_fit": "auto"}, "target.on_device_fit", "true or false"),
    ({"flash_bytes": 0}, "target.flash_bytes", "from 1"),
    ({"ram_bytes": 2.5}, "target.ram_bytes", "integer"),
    ({"flash_kib": 64}, "target.flash_kib", "did you mean 'flash_bytes'"),
])
def test_errors_name_the_field(table, field, words):
    with pytest.raises(SpecError) as err:
        parse_spec({**BASE, "target": table})
    assert err.value.field == field and words in str(err.value)


def test_generic_core_takes_any_int_width():
    assert design_target(target(int_bits=16)).int_bits == 16
