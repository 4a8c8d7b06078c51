"""Tests for design/spec.py: the TOML spec loader and validator."""

from __future__ import annotations

import copy
import math
import pickle

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compassgen.design.spec_templates import THESIS
from compassgen.paths import CHECKOUT

from compassgen.design.spec import (
    FirSpec,
    IirSpec,
    LibrarySpec,
    Spec,
    SpecError,
    load_spec,
    parse_spec,
    spec_to_dict,
)

# A minimal valid spec (required keys only) shaped like the thesis design.
BASE = {
    "library": {"prefix": "lc"},
    "sampling": {"rate_hz": 200.0},
    "fir": {"taps": 20, "passband_edge_hz": 50.0, "stopband_edge_hz": 80.0},
    "iir": {"order": 5, "passband_edge_hz": 50.0, "stopband_edge_hz": 80.0},
}

DELETE = object()  # marker: remove the key/table instead of setting it


def mutate(*changes):
    """BASE with changes applied; each change is ("table.key" | "table", value)."""
    data = copy.deepcopy(BASE)
    for path, value in changes:
        table, _, key = path.partition(".")
        if not key:
            if value is DELETE:
                del data[table]
            else:
                data[table] = value
        elif value is DELETE:
            del data[table][key]
        else:
            data.setdefault(table, {})[key] = value
    return data


# The repository's own spec: the thesis template as `compassgen init` writes it.
REPO_SPEC = CHECKOUT / "compass.toml"


# ---------------------------------------------------------------------------
# The shipped default spec
# ---------------------------------------------------------------------------
def test_repo_spec_is_the_thesis_template_as_init_writes_it():
    assert REPO_SPEC.read_text() == THESIS.render()


def test_default_spec_has_thesis_values():
    spec = load_spec(REPO_SPEC)
    # The filter tables of the thesis; other tables have their own tests.
    assert spec == Spec(
        library=LibrarySpec(prefix="lc"),
        sample_rate_hz=200.0,
        data_format="q15",
        fir=FirSpec(
            taps=20,
            passband_edge_hz=50.0,
            stopband_edge_hz=80.0,
            max_passband_ripple_db=1.0,
            window="kaiser",
            beta=None,
            cutoff_hz=None,
        ),
        iir=IirSpec(
            family="butterworth",
            order=5,
            passband_edge_hz=50.0,
            stopband_edge_hz=80.0,
            max_passband_ripple_db=1.0,
            min_stopband_attenuation_db=40.0,
        ),
        smoothing=spec.smoothing,
        compass=spec.compass,
        atan2=spec.atan2,
        heading=spec.heading,
        declination=spec.declination,
        disturbance=spec.disturbance,
        wmm_table=spec.wmm_table,
        target=spec.target,
        setreset=spec.setreset,
        accelerometer=spec.accelerometer,
    )


def test_load_spec_defaults_to_the_thesis_template():
    assert load_spec() == load_spec(REPO_SPEC)


# ---------------------------------------------------------------------------
# Defaults, coercions and round-trip
# ---------------------------------------------------------------------------
def test_minimal_spec_gets_defaults():
    spec = parse_spec(BASE)
    assert spec.data_format == "q15"
    assert spec.fir.max_passband_ripple_db == 1.0
    assert spec.fir.window == "kaiser"
    assert spec.fir.beta is None and spec.fir.cutoff_hz is None
    assert spec.iir.family == "butterworth"
    assert spec.iir.max_passband_ripple_db == 1.0
    assert spec.iir.min_stopband_attenuation_db == 40.0


def test_ints_accepted_where_floats_expected_and_become_float():
    spec = parse_spec(mutate(("sampling.rate_hz", 200), ("fir.passband_edge_hz", 50), ("fir.beta", 5)))
    assert type(spec.sample_rate_hz) is float and spec.sample_rate_hz == 200.0
    assert type(spec.fir.passband_edge_hz) is float
    assert spec.fir.beta == 5.0


def test_auto_and_explicit_values():
    spec = parse_spec(mutate(("iir.order", "auto"), ("fir.cutoff_hz", 65.0), ("fir.beta", 0)))
    assert spec.iir.order is None
    assert spec.fir.cutoff_hz == 65.0
    assert spec.fir.beta == 0.0


def test_fir_only_and_iir_only():
    assert parse_spec(mutate(("iir", DELETE))).iir is None
    assert parse_spec(mutate(("fir", DELETE))).fir is None


def test_round_trip_default():
    spec = load_spec(REPO_SPEC)
    d = spec_to_dict(spec)
    assert d["fir"]["beta"] == "auto" and d["fir"]["cutoff_hz"] == "auto"
    assert parse_spec(d) == spec
    # Canonical: a second pass gives the identical dict.
    assert spec_to_dict(parse_spec(d)) == d


def test_round_trip_omits_absent_filter_and_keeps_explicit_values():
    spec = parse_spec(mutate(("iir", DELETE), ("fir.beta", 4.5), ("fir.cutoff_hz", 60.0)))
    d = spec_to_dict(spec)
    assert "iir" not in d
    assert d["fir"]["beta"] == 4.5 and d["fir"]["cutoff_hz"] == 60.0
    assert parse_spec(d) == spec


@settings(max_examples=200, deadline=None)
@given(
    rate=st.floats(min_value=1.0, max_value=1e6),
    f1=st.floats(min_value=0.01, max_value=0.98),
    gap=st.floats(min_value=0.001, max_value=0.5),
    taps=st.integers(2, 256),
    order=st.one_of(st.just("auto"), st.integers(1, 10)),
    ripple=st.floats(min_value=0.01, max_value=6.0),
    beta=st.one_of(st.just("auto"), st.floats(min_value=0.0, max_value=30.0)),
)
def test_round_trip_property(rate, f1, gap, taps, order, ripple, beta):
    nyq = rate / 2
    fpass = f1 * nyq
    fstop = min(fpass + gap * nyq, 0.999 * nyq)
    if not 0 < fpass < fstop < nyq:
        return
    data = {
        "library": {"prefix": "x"},
        "sampling": {"rate_hz": rate},
        "fir": {"taps": taps, "passband_edge_hz": fpass, "stopband_edge_hz": fstop,
                "max_passband_ripple_db": ripple, "beta": beta},
        "iir": {"order": order, "passband_edge_hz": fpass, "stopband_edge_hz": fstop,
                "max_passband_ripple_db": ripple, "min_stopband_attenuation_db": ripple + 1},
    }
    spec = parse_spec(data)
    assert parse_spec(spec_to_dict(spec)) == spec


# ---------------------------------------------------------------------------
# SpecError
# ---------------------------------------------------------------------------
def test_spec_error_format_and_attributes():
    e = SpecError("fir.taps", "bad", "x.toml")
    assert str(e) == "x.toml: fir.taps: bad"
    assert (e.field, e.reason, e.source) == ("fir.taps", "bad", "x.toml")
    assert str(SpecError("fir.taps", "bad")) == "fir.taps: bad"
    assert isinstance(e, ValueError)


def test_spec_error_pickles():
    e = pickle.loads(pickle.dumps(SpecError("iir.order", "too low", "a.toml")))
    assert (e.field, e.reason, e.source, str(e)) == ("iir.order", "too low", "a.toml", "a.toml: iir.order: too low")


def test_nyquist_message_exact():
    with pytest.raises(SpecError) as info:
        parse_spec(mutate(("fir.stopband_edge_hz", 120.0)))
    assert str(info.value) == (
        "fir.stopband_edge_hz: 120.0 Hz is at or above Nyquist (100.0 Hz for sampling.rate_hz = 200.0)"
    )


# ---------------------------------------------------------------------------
# Bad specs: (id, data, expected field, key phrase of the reason)
# ---------------------------------------------------------------------------
BAD = [
    # Edges
    ("stop-beyond-nyquist", mutate(("fir.stopband_edge_hz", 120.0)), "fir.stopband_edge_hz", "at or above Nyquist"),
    ("stop-equals-nyquist", mutate(("iir.stopband_edge_hz", 100.0)), "iir.stopband_edge_hz", "at or above Nyquist"),
    ("pass-beyond-nyquist", mutate(("fir.passband_edge_hz", 150.0)), "fir.passband_edge_hz", "at or above Nyquist"),
    ("nyquist-follows-rate", mutate(("sampling.rate_hz", 150.0)), "fir.stopband_edge_hz", "(75.0 Hz for sampling.rate_hz = 150.0)"),
    ("pass-equals-stop", mutate(("fir.stopband_edge_hz", 50.0)), "fir.stopband_edge_hz", "must be above fir.passband_edge_hz"),
    ("pass-above-stop", mutate(("iir.passband_edge_hz", 90.0)), "iir.stopband_edge_hz", "must be above iir.passband_edge_hz"),
    ("negative-edge", mutate(("fir.passband_edge_hz", -5.0)), "fir.passband_edge_hz", "must be > 0"),
    ("zero-edge", mutate(("iir.passband_edge_hz", 0)), "iir.passband_edge_hz", "must be > 0"),
    # FIR taps
    ("taps-too-few", mutate(("fir.taps", 1)), "fir.taps", "integer from 2 to 256"),
    ("taps-too-many", mutate(("fir.taps", 257)), "fir.taps", "integer from 2 to 256"),
    ("taps-float", mutate(("fir.taps", 20.0)), "fir.taps", "got float 20.0"),
    ("taps-bool", mutate(("fir.taps", True)), "fir.taps", "got boolean true"),
    # Unknown names
    ("unknown-key-suggest", mutate(("fir.tapz", 20)), "fir.tapz", "did you mean 'taps'"),
    ("unknown-key-no-match", mutate(("iir.zzz", 1)), "iir.zzz", "unknown key 'zzz' in [iir]"),
    ("unknown-table", mutate(("firr", {"taps": 20})), "firr", "did you mean 'fir'"),
    ("unknown-table-phrase", mutate(("plot", {})), "plot", "unknown table 'plot'"),
    # Types and non-finite numbers
    ("rate-as-string", mutate(("sampling.rate_hz", "200")), "sampling.rate_hz", "must be a number, got string '200'"),
    ("rate-as-bool", mutate(("sampling.rate_hz", True)), "sampling.rate_hz", "got boolean true"),
    ("ripple-nan", mutate(("fir.max_passband_ripple_db", math.nan)), "fir.max_passband_ripple_db", "finite"),
    ("rate-inf", mutate(("sampling.rate_hz", math.inf)), "sampling.rate_hz", "finite"),
    ("edge-neg-inf", mutate(("iir.stopband_edge_hz", -math.inf)), "iir.stopband_edge_hz", "finite"),
    ("rate-zero", mutate(("sampling.rate_hz", 0)), "sampling.rate_hz", "must be > 0"),
    ("table-not-table", mutate(("fir", 3)), "fir", "must be a table"),
    ("prefix-not-string", mutate(("library.prefix", 7)), "library.prefix", "must be a string"),
    # IIR order
    ("order-zero", mutate(("iir.order", 0)), "iir.order", "integer from 1 to 10"),
    ("order-eleven", mutate(("iir.order", 11)), "iir.order", "integer from 1 to 10"),
    ("order-bad-string", mutate(("iir.order", "five")), "iir.order", 'must be "auto" or an integer'),
    ("order-auto-case", mutate(("iir.order", "AUTO")), "iir.order", 'must be "auto" or an integer'),
    # FIR cutoff / beta / window
    ("cutoff-at-pass", mutate(("fir.cutoff_hz", 50.0)), "fir.cutoff_hz", "strictly between"),
    ("cutoff-above-stop", mutate(("fir.cutoff_hz", 90.0)), "fir.cutoff_hz", "strictly between"),
    ("cutoff-bad-string", mutate(("fir.cutoff_hz", "middle")), "fir.cutoff_hz", 'a number or "auto"'),
    ("beta-negative", mutate(("fir.beta", -1.0)), "fir.beta", "in [0.0, 30.0]"),
    ("beta-too-big", mutate(("fir.beta", 31)), "fir.beta", "in [0.0, 30.0]"),
    ("window-unknown", mutate(("fir.window", "hamming")), "fir.window", "allowed: 'kaiser'"),
    # IIR family / ripple / attenuation
    ("family-unknown", mutate(("iir.family", "chebyshev1")), "iir.family", "allowed: 'butterworth'"),
    ("atten-equals-ripple", mutate(("iir.min_stopband_attenuation_db", 1.0)), "iir.min_stopband_attenuation_db", "greater than iir.max_passband_ripple_db"),
    ("atten-below-ripple", mutate(("iir.max_passband_ripple_db", 3.0), ("iir.min_stopband_attenuation_db", 2.0)), "iir.min_stopband_attenuation_db", "greater than iir.max_passband_ripple_db"),
    ("atten-too-big", mutate(("iir.min_stopband_attenuation_db", 151.0)), "iir.min_stopband_attenuation_db", "at most 150.0 dB"),
    ("ripple-zero", mutate(("iir.max_passband_ripple_db", 0.0)), "iir.max_passband_ripple_db", "must be > 0 and <= 6.0 dB"),
    ("ripple-too-big", mutate(("fir.max_passband_ripple_db", 6.5)), "fir.max_passband_ripple_db", "must be > 0 and <= 6.0 dB"),
    # Missing required
    ("missing-taps", mutate(("fir.taps", DELETE)), "fir.taps", "required key 'taps' is missing"),
    ("missing-order", mutate(("iir.order", DELETE)), "iir.order", "required key 'order' is missing"),
    ("missing-stop", mutate(("iir.stopband_edge_hz", DELETE)), "iir.stopband_edge_hz", "is missing"),
    ("missing-prefix", mutate(("library.prefix", DELETE)), "library.prefix", "required key 'prefix' is missing"),
    ("missing-rate", mutate(("sampling.rate_hz", DELETE)), "sampling.rate_hz", "required key 'rate_hz' is missing"),
    ("missing-sampling-table", mutate(("sampling", DELETE)), "sampling", "required table [sampling] is missing"),
    # Prefix
    ("prefix-uppercase", mutate(("library.prefix", "LC")), "library.prefix", "lower-case letter"),
    ("prefix-c-keyword", mutate(("library.prefix", "int")), "library.prefix", "C keyword"),
    ("prefix-c23-keyword", mutate(("library.prefix", "bool")), "library.prefix", "C keyword"),
    ("prefix-too-long", mutate(("library.prefix", "abcdefghijklm")), "library.prefix", "at most 12 characters"),
    ("prefix-leading-digit", mutate(("library.prefix", "1lc")), "library.prefix", "not a valid prefix"),
    ("prefix-empty", mutate(("library.prefix", "")), "library.prefix", "not a valid prefix"),
    # Format / structure
    ("data-format-q31", mutate(("sampling.data_format", "q31")), "sampling.data_format", "allowed: 'q15'"),
    ("no-filter-table", mutate(("fir", DELETE), ("iir", DELETE)), "<root>", "at least one of [fir], [iir] or [smoothing]"),
]


def test_bad_cases_are_distinct():
    ids = [case[0] for case in BAD]
    assert len(set(ids)) == len(ids) >= 20
    datas = [repr(case[1]) for case in BAD]
    assert len(set(datas)) == len(datas)


@pytest.mark.parametrize("data, field, phrase", [case[1:] for case in BAD], ids=[case[0] for case in BAD])
def test_bad_spec(data, field, phrase):
    with pytest.raises(SpecError) as info:
        parse_spec(data, source="bad.toml")
    err = info.value
    assert err.field == field
    assert phrase in err.reason
    assert err.source == "bad.toml"
    assert str(err) == f"bad.toml: {field}: {err.reason}"


def test_prefix_max_length_ok():
    assert parse_spec(mutate(("library.prefix", "abcdefghijkl"))).library.prefix == "abcdefghijkl"


def test_non_dict_root():
    with pytest.raises(SpecError) as info:
        parse_spec([1, 2])
    assert info.value.field == "<root>"


def test_unknown_key_reported_before_missing_key():
    # A typo for a required key is reported as the typo, with the fix.
    data = mutate(("fir.taps", DELETE), ("fir.tap", 20))
    with pytest.raises(SpecError) as info:
        parse_spec(data)
    assert info.value.field == "fir.tap"
    assert "did you mean 'taps'" in info.value.reason


# ---------------------------------------------------------------------------
# load_spec on files
# ---------------------------------------------------------------------------
GOOD_TOML = """\
[library]
prefix = "lc"
[sampling]
rate_hz = 200
[fir]
taps = 20
passband_edge_hz = 50
stopband_edge_hz = 80
"""


def test_load_spec_from_file(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(GOOD_TOML)
    spec = load_spec(p)
    assert spec.sample_rate_hz == 200.0 and spec.fir.taps == 20 and spec.iir is None
    assert load_spec(str(p)) == spec


def test_toml_syntax_error_has_line_number(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text('[library]\nprefix = "lc"\nrate_hz = = 200\n')
    with pytest.raises(SpecError) as info:
        load_spec(p)
    err = info.value
    assert err.field == "<toml>"
    assert "line 3" in err.reason
    assert err.source == str(p)
    assert str(err).startswith(f"{p}: <toml>: ")


def test_file_errors_carry_source(tmp_path):
    p = tmp_path / "nan.toml"
    p.write_text(GOOD_TOML.replace("rate_hz = 200", "rate_hz = nan"))
    with pytest.raises(SpecError) as info:
        load_spec(p)
    assert info.value.field == "sampling.rate_hz"
    assert str(info.value).startswith(f"{p}: sampling.rate_hz: ")


def test_toml_inf_rejected(tmp_path):
    p = tmp_path / "inf.toml"
    p.write_text(GOOD_TOML.replace("taps = 20", "taps = 20\nbeta = inf"))
    with pytest.raises(SpecError) as info:
        load_spec(p)
    assert info.value.field == "fir.beta" and "finite" in info.value.reason


def test_non_utf8_file(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes(GOOD_TOML.encode() + b'# caf\xe9\n')
    with pytest.raises(SpecError) as info:
        load_spec(p)
    assert info.value.field == "<toml>" and "UTF-8" in info.value.reason


def test_missing_file_raises_oserror(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_spec(tmp_path / "nope.toml")
