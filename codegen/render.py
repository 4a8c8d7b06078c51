"""THE template renderer: the fixed C of every kernel lives in codegen/templates/*.in
(real C, or CMake/Make, with placeholders); the emitters compute only the values.

One placeholder syntax, `{{name}}` (a C identifier in double braces, which our C never
writes otherwise, so a stray `{{` or `}}` in a template is an error too):

- inline, `{{name}}` is replaced by the value (a str or an int);
- alone on its line, after indentation, it stands for lines: every line of the value
  is indented like the placeholder (blank lines stay empty), so a computed block (or a
  rendered template) lines up with the template's C. A str value gives its lines (a final
  newline only ends the last one; "" leaves a blank line); a list of str gives one line
  per item, none for an empty list (an optional statement).

The prefix is a placeholder too: `render(..., prefix="lc")` supplies `{{p}}` = lc and
`{{P}}` = LC (`{{p}}_cal_correct`, `{{P}}_CAL_OK`); a template may use either, both or
neither. Rendering fails loudly, naming the template: a placeholder without a value or
a value no placeholder uses is a KeyError, so a typo cannot silently emit wrong C.
"""
from __future__ import annotations

import re
import textwrap
from functools import lru_cache
from importlib import resources

PLACEHOLDER = re.compile(r"\{\{([A-Za-z_][A-Za-z0-9_]*)\}\}")
BLOCK = re.compile(r"([ \t]*)\{\{([A-Za-z_][A-Za-z0-9_]*)\}\}")
PREFIX_NAMES = ("p", "P")


@lru_cache(maxsize=None)
def load_template(name: str) -> str:
    """The text of codegen/templates/<name>, read as package data (works from a wheel)."""
    return resources.files(__package__).joinpath("templates", name).read_text(encoding="utf-8")


def placeholders(template: str) -> set[str]:
    """The placeholder names a template uses (the prefix's included)."""
    return set(PLACEHOLDER.findall(load_template(template)))


def template_names() -> list[str]:
    """Every template shipped with the package."""
    folder = resources.files(__package__).joinpath("templates")
    return sorted(entry.name for entry in folder.iterdir() if entry.name.endswith(".in"))


def render(template: str, prefix: str | None = None, **values) -> str:
    """codegen/templates/<template> with every placeholder replaced (see the module doc)."""
    return fill(template, load_template(template), prefix, values)


def fill(template: str, text: str, prefix: str | None, values: dict) -> str:
    """`text` (the template named `template` in errors) with every placeholder replaced."""
    if prefix is not None:
        clash = set(PREFIX_NAMES) & set(values)
        if clash:
            raise KeyError(f"template {template}: {sorted(clash)} are the prefix placeholders, not values")
        values = {**values, "p": prefix, "P": prefix.upper()}
    used: set[str] = set()

    def value_of(name: str):
        if name not in values:
            raise KeyError(f"template {template}: no value for placeholder {{{{{name}}}}}")
        used.add(name)
        return values[name]

    def scalar(name: str) -> str:
        value = value_of(name)
        if not isinstance(value, (str, int)) or isinstance(value, bool):
            raise TypeError(f"template {template}: {{{{{name}}}}} takes a str or an int here, "
                            f"not {type(value).__name__}")
        return str(value)

    out = []
    for number, line in enumerate(text.split("\n"), start=1):
        stray = PLACEHOLDER.sub("", line)
        if "{{" in stray or "}}" in stray:
            raise ValueError(f"template {template}, line {number}: a '{{{{' or '}}}}' that is no placeholder")
        block = BLOCK.fullmatch(line)
        if block is None:
            out.append(PLACEHOLDER.sub(lambda match: scalar(match.group(1)), line))
            continue
        indentation, name = block.groups()
        lines = values.get(name)
        if isinstance(lines, (list, tuple)):
            used.add(name)
            if lines:
                out.append(textwrap.indent("\n".join(lines), indentation))
        else:
            out.append(textwrap.indent(scalar(name).removesuffix("\n"), indentation))
    unused = set(values) - used - (set(PREFIX_NAMES) if prefix is not None else set())
    if unused:
        raise KeyError(f"template {template}: value(s) for {sorted(unused)} given but no placeholder uses them")
    return "\n".join(out)
