"""The spec schema (design/schema.py) is what the validator does: every documented
default, range and choice is checked against parse_spec's behaviour, and docs/spec.md
and the repository's compass.toml are what the schema renders."""
from __future__ import annotations

import copy
import math

import pytest

from compassgen.design import schema
from compassgen.design.spec import SpecError, parse_spec, spec_to_dict
from compassgen.design.spec_docs import render_markdown
from compassgen.design.spec_templates import THESIS
from compassgen.paths import CHECKOUT

# Tables a spec may leave out entirely; the thesis template has them all.
BASE = THESIS.values


def keys():
    """(table, key path, Key) for every key, inline-table keys as "limit.threshold"."""
    for table in schema.SCHEMA:
        for key in table.keys:
            if key.kind == "table":
                for sub in key.keys:
                    yield table.name, f"{key.name}.{sub.name}", sub
            else:
                yield table.name, key.name, key


def with_value(table: str, path: str, value):
    data = copy.deepcopy(BASE)
    if table == "declination" and path != "degrees":
        data["declination"] = {"latitude_deg": 30.0, "longitude_deg": 104.0, "date": "2022-06-01"}
    head, _, sub = path.partition(".")
    target = data[table][head] if sub else data[table]
    if value is DELETE:
        target.pop(sub or head, None)
    else:
        target[sub or head] = value
    return data


DELETE = object()
NUMERIC = [(t, p, k) for t, p, k in keys() if k.kind in ("integer", "number") and (k.minimum is not None
                                                                                   or k.maximum is not None)]


def test_docs_spec_md_is_the_rendered_schema():
    assert (CHECKOUT / "docs" / "spec.md").read_text() == render_markdown()


def test_repo_compass_toml_is_init_output():
    assert (CHECKOUT / "compass.toml").read_text() == THESIS.render()


def test_validator_accepts_exactly_the_schema_tables_and_keys():
    spec = parse_spec(BASE)
    out = spec_to_dict(spec)
    for table in schema.SCHEMA:
        if table.name in out:
            assert set(out[table.name]) <= set(table.key_names), table.name
    with pytest.raises(SpecError) as info:
        parse_spec({**copy.deepcopy(BASE), "nonsense": {}})
    assert info.value.field == "nonsense"


@pytest.mark.parametrize("table, path, key", [k for k in keys() if not k[2].required and k[2].default is not None],
                         ids=lambda v: v if isinstance(v, str) else "")
def test_documented_default_is_the_parsed_default(table, path, key):
    data = with_value(table, path, DELETE)
    out = spec_to_dict(parse_spec(data))
    head, _, sub = path.partition(".")
    got = out[table][head][sub] if sub else out[table].get(head)
    assert got == key.default, f"{table}.{path}: documented {key.default!r}, parsed {got!r}"


@pytest.mark.parametrize("table, path, key", [k for k in keys() if k[2].required], ids=lambda v: v if isinstance(v, str) else "")
def test_documented_required_key_is_required(table, path, key):
    with pytest.raises(SpecError) as info:
        parse_spec(with_value(table, path, DELETE))
    assert info.value.field == f"{table}.{path}" and "missing" in info.value.reason


@pytest.mark.parametrize("table, path, key", NUMERIC, ids=lambda v: v if isinstance(v, str) else "")
def test_documented_range_is_enforced(table, path, key):
    step = 1 if key.kind == "integer" else 1e-6 * max(1.0, abs(key.maximum or key.minimum or 1.0))
    for bound, outside, exclusive in ((key.minimum, -step, key.exclusive_minimum),
                                      (key.maximum, step, key.exclusive_maximum)):
        if bound is None:
            continue
        bad = bound if exclusive else bound + outside
        with pytest.raises(SpecError) as info:
            parse_spec(with_value(table, path, bad))
        assert info.value.field.startswith(f"{table}."), info.value
        assert key.range_text() in info.value.reason or "out of range" in info.value.reason \
            or "outside" in info.value.reason or "must be" in info.value.reason


@pytest.mark.parametrize("table, path, key", [k for k in keys() if k[2].kind == "choice"],
                         ids=lambda v: v if isinstance(v, str) else "")
def test_documented_choices_are_the_accepted_ones(table, path, key):
    for choice in key.choices:
        parse_spec(with_value(table, path, choice))
    with pytest.raises(SpecError) as info:
        parse_spec(with_value(table, path, "not-a-choice"))
    assert info.value.field == f"{table}.{path}"
    assert all(repr(c) in info.value.reason for c in key.choices)


def test_range_text_reads_as_documented():
    ripple = schema.TABLES["fir"].key("max_passband_ripple_db")
    assert ripple.range_text() == "> 0 and <= 6.0 dB"
    assert schema.TABLES["fir"].key("taps").range_text() == "an integer from 2 to 256"
    assert schema.TABLES["fir"].key("beta").range_text() == "in [0.0, 30.0]"
    assert not ripple.in_range(0.0) and ripple.in_range(6.0) and not ripple.in_range(math.nextafter(6.0, 7.0))
