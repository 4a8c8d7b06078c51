"""The results of `compassgen mutants` as Markdown: the per-file table, the survivors and
the equivalent mutants, and the block of a document (docs/mutation.md) they replace."""
from __future__ import annotations

from collections import Counter

BEGIN = "<!-- mutants:begin -->"
END = "<!-- mutants:end -->"
COUNTED = ("killed", "survived")
COLUMNS = ("invalid", "equivalent", "killed", "survived", "error")


def _score(counts: Counter) -> float | None:
    tested = sum(counts[s] for s in COUNTED)
    return 100.0 * counts["killed"] / tested if tested else None


def scores(document: dict) -> list[dict]:
    """One row per file (and a last one, file "all"): verdict counts and the score
    killed / (killed + survived) in percent (None when nothing was tested)."""
    rows, total = [], Counter()
    for name in sorted({v["file"] for v in document["mutants"]}):
        of_file = [v for v in document["mutants"] if v["file"] == name]
        counts = Counter(v["status"] for v in of_file)
        total.update(counts)
        rows.append({"file": name, "kernel": of_file[0]["kernel"], "mutants": len(of_file),
                     **{c: counts[c] for c in COLUMNS}, "score": _score(counts)})
    rows.append({"file": "all", "kernel": "", "mutants": sum(total.values()), **{c: total[c] for c in COLUMNS},
                 "score": _score(total)})
    return rows


def _percent(score: float | None) -> str:
    return "-" if score is None else f"{score:.1f} %"


def _code(text: str) -> str:
    return "`" + text.replace("|", "\\|").replace("`", "'") + "`"


def render_markdown(document: dict) -> str:
    selection = document["selection"]
    chosen = "every mutant"
    if selection["sample_per_file"]:
        chosen = f"{selection['sample_per_file']} mutants per file (seed {selection['seed']})"
    if selection.get("total"):
        chosen = f"{selection['total']} mutants of all files (seed {selection['seed']})"
    if selection["rerun"] or selection.get("only"):
        chosen = ", ".join(([f"the survivors of {selection['rerun']}"] if selection["rerun"] else [])
                           + selection.get("only", []))
    if selection["files"] or selection["operators"]:
        chosen += " of " + ", ".join(selection["files"] + selection["operators"])
    lines = [f"compassgen {document['generator_version']}: {chosen}, {len(document['mutants'])} mutants, "
             f"{document['seconds'] / 60:.1f} min; equivalence by object code on {', '.join(document['builds'])}.",
             "", "| file | kernel | mutants | invalid | equivalent | killed | survived | error | score |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for row in scores(document):
        name = "**all**" if row["file"] == "all" else row["file"]
        lines.append(f"| {name} | {row['kernel']} | {row['mutants']} | "
                     + " | ".join(str(row[c]) for c in COLUMNS) + f" | {_percent(row['score'])} |")
    by_operator = Counter((v["operator"], v["status"]) for v in document["mutants"])
    operators = sorted({op for op, _ in by_operator})
    lines += ["", "| operator | " + " | ".join(COLUMNS) + " | score |", "|---|" + "---:|" * (len(COLUMNS) + 1)]
    for op in operators:
        counts = Counter({status: n for (o, status), n in by_operator.items() if o == op})
        lines.append(f"| {op} | " + " | ".join(str(counts[c]) for c in COLUMNS) + f" | {_percent(_score(counts))} |")
    for title, status in (("Survivors", "survived"), ("Errors", "error")):
        listed = [v for v in document["mutants"] if v["status"] == status]
        if listed:
            lines += ["", f"## {title}", "", "| mutant | line | change | detail |", "|---|---:|---|---|"]
            lines += [f"| {v['id']} | {v['line']} | {_code(v['change'])} | {v['detail']} |" for v in listed]
    equivalent = [v for v in document["mutants"] if v["status"] == "equivalent"]
    if equivalent:
        lines += ["", "## Equivalent mutants", "", "| mutant | line | change | why |", "|---|---:|---|---|"]
        lines += [f"| {v['id']} | {v['line']} | {_code(v['change'])} | {v['detail']} |" for v in equivalent]
    return "\n".join(lines) + "\n"


def replace_block(text: str, markdown: str) -> str:
    """text with the lines between BEGIN and END replaced by markdown."""
    if text.count(BEGIN) != 1 or text.count(END) != 1 or text.index(BEGIN) > text.index(END):
        raise ValueError(f"the document needs one {BEGIN} line before one {END} line")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n{markdown}{END}{tail}"
