"""codegen/render.py: one placeholder syntax for every C template, loud on a typo, and
every template in codegen/templates is used and renders completely."""
from __future__ import annotations

import dataclasses

import pytest

from compassgen.codegen import render as render_module
from compassgen.codegen.atan2_c import emit_atan2
from compassgen.codegen.build_files import emit_build_files
from compassgen.codegen.calibration3d_c import emit_calibration3d
from compassgen.codegen.calibration_c import emit_calibration, emit_params_header
from compassgen.codegen.common_c import emit_fixed_header
from compassgen.codegen.compass_c import emit_compass
from compassgen.codegen.disturbance_c import emit_disturbance
from compassgen.codegen.fir_c import emit_fir
from compassgen.codegen.frame_c import emit_frame
from compassgen.codegen.heading_c import emit_heading
from compassgen.codegen.iir_c import emit_iir
from compassgen.codegen.render import PLACEHOLDER, fill, render, template_names
from compassgen.codegen.setreset_c import emit_setreset
from compassgen.codegen.smoothing_c import emit_smoothing
from compassgen.codegen.wmm_table_c import emit_wmm_table
from compassgen.design.atan2 import design_atan2
from compassgen.design.calibration.kernel import identity_params
from compassgen.design.heading import design_heading
from compassgen.design.iir import design_iir
from compassgen.design.smoothing import design_smoothing
from compassgen.design.spec import parse_spec

TEXT = """\
int16_t {{p}}_{{name}}(void)
{
    {{body}}
    return {{P}}_ZERO;
}
"""


def test_inline_block_and_prefix():
    out = fill("t.c.in", TEXT, "acme", {"name": "zero", "body": "int16_t a;\n\nint16_t b;\n"})
    assert out == ("int16_t acme_zero(void)\n{\n    int16_t a;\n\n    int16_t b;\n"
                   "    return ACME_ZERO;\n}\n")


def test_list_value_gives_one_line_per_item_and_none_for_empty():
    with_lines = fill("t.c.in", TEXT, "lc", {"name": "z", "body": ["a();", "b();"]})
    assert "    a();\n    b();\n    return LC_ZERO;" in with_lines
    without = fill("t.c.in", TEXT, "lc", {"name": "z", "body": []})
    assert "{\n    return LC_ZERO;" in without
    # an empty str keeps the line (blank), unlike an empty list
    assert "{\n\n    return LC_ZERO;" in fill("t.c.in", TEXT, "lc", {"name": "z", "body": ""})


def test_unknown_placeholder_names_template_and_placeholder():
    with pytest.raises(KeyError, match=r"t\.c\.in.*\{\{body\}\}"):
        fill("t.c.in", TEXT, "lc", {"name": "zero"})
    # a real template: the same error naming the file
    with pytest.raises(KeyError, match=r"filter\.h\.in.*\{\{reset\}\}"):
        render("filter.h.in", init="void f(void)", step="void g(void)", process="void h(void)")


def test_prefix_placeholder_needs_a_prefix():
    with pytest.raises(KeyError, match=r"t\.c\.in.*\{\{p\}\}"):
        fill("t.c.in", TEXT, None, {"name": "zero", "body": ""})


def test_unused_value_is_an_error():
    with pytest.raises(KeyError, match=r"t\.c\.in.*'nmae'"):
        fill("t.c.in", TEXT, "lc", {"name": "zero", "body": "", "nmae": "typo"})
    # p/P are given only through the prefix
    with pytest.raises(KeyError, match="prefix placeholders"):
        fill("t.c.in", TEXT, "lc", {"name": "zero", "body": "", "p": "lc"})


def test_stray_braces_and_wrong_types_are_errors():
    with pytest.raises(ValueError, match=r"t\.c\.in, line 1"):
        fill("t.c.in", "x = {{ name }};\n", None, {})
    with pytest.raises(TypeError, match=r"\{\{name\}\}"):
        fill("t.c.in", "x = {{name}};\n", None, {"name": ["a", "b"]})


def every_emitted_text(designs) -> dict[str, str]:
    """Every emitter's output for the thesis design, plus what the thesis does not
    exercise: the polynomial atan2, the q15 IIR structure, a long median-average window,
    a device parameter header and other targets' choices."""
    prefix, spec_name = designs.prefix, "compass.toml"
    kernels = [emit_fir(designs.fir, prefix, spec_name), emit_iir(designs.iir, prefix, spec_name),
               *(emit_smoothing(d, prefix, spec_name) for d in designs.smoothing),
               emit_atan2(designs.atan2, prefix, spec_name), emit_heading(designs.heading, prefix, spec_name),
               emit_calibration(designs.calibration, prefix, spec_name),
               emit_disturbance(designs.disturbance, prefix, spec_name),
               emit_wmm_table(designs.wmm_table, prefix, spec_name),
               emit_calibration3d(designs.calibration3d, prefix, spec_name),
               emit_setreset(designs.setreset, prefix, spec_name), emit_frame(designs.frame, prefix, spec_name),
               emit_compass(designs.compass, prefix, spec_name)]
    polynomial = parse_spec({"library": {"prefix": "lc"}, "sampling": {"rate_hz": 200.0},
                             "atan2": {"method": "polynomial"}})
    kernels.append(emit_atan2(design_atan2(polynomial.atan2), "lc", "polynomial.toml"))
    q15 = parse_spec({"library": {"prefix": "lc"}, "sampling": {"rate_hz": 200.0},
                      "iir": {"order": 5, "passband_edge_hz": 50.0, "stopband_edge_hz": 80.0,
                              "structure": "q15", "max_error_lsb": 100.0}})
    kernels.append(emit_iir(design_iir(q15.iir, 200.0), "lc", "q15.toml"))
    # a median-average window too long for its extreme searches to be written out per sample
    kernels.append(emit_smoothing(design_smoothing("median_average", window=40), "lc", "wide.toml"))
    # the int32 heading path (the thesis's targets on a core without a 32 x 32 -> 64 multiply)
    h = designs.heading
    reduced = design_heading(h.spec, h.atan2, h.declination, long_multiply=False)
    assert reduced.path == "int32" and h.path == "int64"
    kernels.append(emit_heading(reduced, "lc", "m0plus.toml", name="heading_int32"))
    # the step that evaluates once a block (both chains in the block median-average)
    chain = ("median_average_block",)
    kernels.append(emit_compass(dataclasses.replace(designs.compass, mag_filters=chain, accel_filters=chain,
                                                    period=designs.median_average_block.window),
                                "lc", "block.toml"))
    texts = {f"{kernel.name}:{path}": text for kernel in kernels for path, text in kernel.files.items()}
    texts["fixed"] = emit_fixed_header(prefix, spec_name, "0.0.0", "0" * 64, rom_tables=True)
    # what other [target] tables choose: the bit-by-bit square root, the correction without the fits
    texts["fixed_bitwise"] = emit_fixed_header(prefix, spec_name, "0.0.0", "0" * 64, sqrt="bitwise")
    texts.update({f"no_fit:{path}": text for path, text in
                  emit_calibration(designs.calibration, prefix, spec_name, on_device_fit=False).files.items()})
    texts.update(emit_build_files(prefix, ["src/lc_fir.c", "src/lc_iir.c"], spec_name))
    texts["params"] = emit_params_header(identity_params(), prefix, "device", "Device calibration.")
    return texts


def test_every_template_is_used_and_renders_completely(monkeypatch, designs):
    """Every template in codegen/templates is rendered by some emitter, and none leaves a
    placeholder behind in the output."""
    loaded = []
    load = render_module.load_template

    def recording(name):
        loaded.append(name)
        return load(name)

    monkeypatch.setattr(render_module, "load_template", recording)
    texts = every_emitted_text(designs)
    assert designs.atan2.method == "table"      # the polynomial comes from the extra spec
    assert designs.iir.structure == "q31"       # and q15 from the extra IIR
    assert sorted(set(loaded)) == template_names()
    assert len(template_names()) > 20
    for path, text in texts.items():
        assert not PLACEHOLDER.search(text), f"{path}: {PLACEHOLDER.search(text).group(0)} left over"
        assert "{{" not in text and "}}" not in text, path
