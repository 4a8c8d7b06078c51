"""Single-site mutants of a generated C file: where each mutation operator applies, and
the mutated text.

A small C tokenizer (comments, string and character literals, preprocessor lines,
numbers, identifiers, punctuators; longest match first) finds the sites; nothing is
parsed beyond what an operator needs. The operators (issue 19):

    arith       binary + <-> -, and += <-> -=
    relational  < -> <=, <= -> <, > -> >=, >= -> >
    equality    == <-> !=
    logical     && <-> ||
    constant    an integer literal +1 and -1 (not below 0); array sizes in declarations (every dimension)
                are left alone (a larger array changes no behaviour, a smaller one does
                not compile). `shift` when the literal is a shift amount (the right
                operand of << / >>, or the last argument of a *shift* call)
    shift       a shift by a variable: x >> s -> x >> (s + 1u) and x >> (s - 1u)
    delete      an assignment or increment statement removed (replaced by `;`)

Preprocessor lines are not mutated, except the value of an object-like
`#define NAME value` (a constant the code uses). Every site is named by the function
it is in and its position there, so a name survives edits elsewhere in the file.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

PUNCTUATORS = sorted("""
    <<= >>= ... -> ++ -- << >> <= >= == != && || += -= *= /= %= &= |= ^= ##
    [ ] ( ) { } . & * + - ~ ! / % < > ^ | ? : ; = , #
""".split(), key=len, reverse=True)
KEYWORDS = frozenset("""
    auto break case char const continue default do double else enum extern float for goto
    if inline int long register restrict return short signed sizeof static struct switch
    typedef union unsigned void volatile while _Bool bool
""".split())
ASSIGNMENTS = frozenset("= += -= *= /= %= &= |= ^= <<= >>=".split())
SWAPS = {"+": ("arith", "-"), "-": ("arith", "+"), "+=": ("arith", "-="), "-=": ("arith", "+="),
         "<": ("relational", "<="), "<=": ("relational", "<"), ">": ("relational", ">="),
         ">=": ("relational", ">"), "==": ("equality", "!="), "!=": ("equality", "=="),
         "&&": ("logical", "||"), "||": ("logical", "&&")}
OPERATORS = ("arith", "relational", "equality", "logical", "constant", "shift", "delete")

_TOKEN = re.compile(r"""
    (?P<space>\s+)
  | (?P<comment>/\*.*?\*/|//[^\n]*)
  | (?P<string>"(?:\\.|[^"\\\n])*"|'(?:\\.|[^'\\\n])*')
  | (?P<number>\.?[0-9](?:[eEpP][+-]|[0-9A-Za-z_.])*)
  | (?P<ident>[A-Za-z_][A-Za-z_0-9]*)
  | (?P<punct>""" + "|".join(re.escape(p) for p in PUNCTUATORS) + r""")
""", re.VERBOSE | re.DOTALL)
_DEFINE = re.compile(r"#\s*define\s+[A-Za-z_][A-Za-z_0-9]*(?=[ \t])")
_INTEGER = re.compile(r"(?P<digits>0[xX][0-9A-Fa-f]+|[0-9]+)(?P<suffix>[uUlL]*)$")


@dataclass(frozen=True)
class Token:
    kind: str        # number, ident, punct
    text: str
    start: int       # offset in the file text
    line: int        # 1-based


@dataclass(frozen=True)
class Mutant:
    file: str        # the file's name, e.g. lc_heading.c
    function: str    # the function the site is in ("" at file scope: a #define)
    index: int       # the site's position among the function's mutants
    operator: str    # one of OPERATORS
    line: int
    start: int       # [start, end) of the file text is replaced by `replacement`
    end: int
    original: str
    replacement: str

    @property
    def id(self) -> str:
        """Stable name: file, function, position in the function."""
        return f"{self.file}:{self.function or '<file>'}:{self.index}"

    def apply(self, text: str) -> str:
        assert text[self.start:self.end] == self.original, (self.id, text[self.start:self.end], self.original)
        return text[:self.start] + self.replacement + text[self.end:]

    def describe(self, text: str) -> str:
        """The source line with the change written in, e.g. `(v[1] >= -128)` for `>`."""
        first = text.rfind("\n", 0, self.start) + 1
        last = text.find("\n", self.end)
        last = len(text) if last < 0 else last
        before, after = text[first:self.start].lstrip(), text[self.end:last].rstrip()
        return f"{before}[{self.original} -> {self.replacement}]{after}"


def tokenize(text: str) -> list[Token]:
    """The code tokens of a C file: no spaces, comments or preprocessor lines, except the
    value tokens of object-like #define lines."""
    tokens: list[Token] = []
    pos, line = 0, 1
    at_line_start = True
    while pos < len(text):
        if at_line_start:
            stripped = len(text[pos:]) - len(text[pos:].lstrip(" \t"))
            if text.startswith("#", pos + stripped):
                end = _directive_end(text, pos)
                body = _DEFINE.match(text, pos + stripped, end)
                if body and "(" not in text[body.end():body.end() + 1]:
                    tokens.extend(t for t in _scan(text, body.end(), end, line) if t.kind != "punct" or
                                  t.text in "()-")
                line += text.count("\n", pos, end)
                pos = end
                continue
        match = _TOKEN.match(text, pos)
        if match is None:
            raise ValueError(f"line {line}: cannot tokenize {text[pos:pos + 20]!r}")
        kind, value = match.lastgroup, match.group()
        if kind in ("number", "ident", "punct", "string"):
            tokens.append(Token(kind, value, pos, line))
        newlines = value.count("\n")
        line += newlines
        at_line_start = newlines > 0 if kind in ("space", "comment") else False
        pos = match.end()
    return tokens


def _directive_end(text: str, pos: int) -> int:
    """End of the preprocessor line starting at pos (backslash continuations followed)."""
    end = pos
    while True:
        newline = text.find("\n", end)
        if newline < 0:
            return len(text)
        if text[newline - 1] != "\\":
            return newline
        end = newline + 1


def _scan(text: str, start: int, end: int, line: int) -> list[Token]:
    tokens, pos = [], start
    while pos < end:
        match = _TOKEN.match(text, pos, end)
        if match is None:
            break
        if match.lastgroup in ("number", "ident", "punct"):
            tokens.append(Token(match.lastgroup, match.group(), pos, line))
        pos = match.end()
    return tokens


def _is_operand_end(token: Token | None) -> bool:
    """Whether a + or - after this token is binary."""
    if token is None:
        return False
    if token.kind == "number" or token.text in (")", "]"):
        return True
    return token.kind == "ident" and token.text not in KEYWORDS


def _constant_mutants(token: Token) -> list[str]:
    match = _INTEGER.match(token.text)
    if match is None:
        return []
    digits, suffix = match["digits"], match["suffix"]
    value = int(digits, 0)
    out = []
    for new in (value + 1, value - 1):
        if new < 0:
            continue
        if digits[:2] in ("0x", "0X"):
            hexdigits = f"{new:0{len(digits) - 2}X}" if digits[2:].isupper() or digits[2:].isdigit() \
                else f"{new:0{len(digits) - 2}x}"
            out.append(f"{digits[:2]}{hexdigits}{suffix}")
        else:
            out.append(f"{new}{suffix}")
    return out


class _Walker:
    """One pass over the tokens: the function each token is in, brace/paren depths,
    statement starts."""

    def __init__(self, tokens: list[Token]):
        self.tokens = tokens
        self.function: list[str] = [""] * len(tokens)
        self.statement_start: list[bool] = [False] * len(tokens)
        self.in_declarator: list[bool] = [False] * len(tokens)
        self.close: dict[int, int] = {}
        self._walk()

    def _walk(self) -> None:
        braces, parens, current, candidate = 0, 0, "", ""
        stack: list[int] = []
        previous = ";"
        declarator_depth = []
        declarator_ends: set[int] = set()       # the `]` of each declared array size
        for i, t in enumerate(self.tokens):
            if t.text in "([{" and t.kind == "punct":
                stack.append(i)
            elif t.text in ")]}" and t.kind == "punct" and stack:
                self.close[stack.pop()] = i
        for i, t in enumerate(self.tokens):
            if t.kind == "punct" and t.text == "(":
                if braces == 0 and parens == 0 and i > 0 and self.tokens[i - 1].kind == "ident":
                    candidate = self.tokens[i - 1].text
                parens += 1
            elif t.kind == "punct" and t.text == ")":
                parens -= 1
            elif t.kind == "punct" and t.text == "{" and parens == 0:
                if braces == 0:
                    current = candidate if previous == ")" else current
                braces += 1
            elif t.kind == "punct" and t.text == "}" and parens == 0:
                braces -= 1
                if braces == 0:
                    current = ""
            elif t.kind == "punct" and t.text == "[" and i >= 2 and (
                    (self.tokens[i - 1].kind == "ident" and self.tokens[i - 2].kind == "ident"
                     and self.tokens[i - 2].text not in ("return",))
                    or (i - 1) in declarator_ends):     # a further dimension: `name[13][3]`
                declarator_depth.append(self.close.get(i, i))
                declarator_ends.add(self.close.get(i, i))
            self.function[i] = current if braces > 0 or t.kind == "punct" and t.text == "}" else ""
            self.statement_start[i] = braces > 0 and parens == 0 and previous in (";", "{", "}")
            self.in_declarator[i] = any(i < end for end in declarator_depth)
            declarator_depth = [end for end in declarator_depth if end > i]
            previous = t.text if t.kind == "punct" else t.kind


def _statement_end(tokens: list[Token], start: int) -> int | None:
    """Index of the `;` ending the statement at `start` (None if it holds a block)."""
    depth = 0
    for j in range(start, len(tokens)):
        text = tokens[j].text if tokens[j].kind == "punct" else ""
        if text in ("(", "["):
            depth += 1
        elif text in (")", "]"):
            depth -= 1
        elif text in ("{", "}"):
            return None
        elif text == ";" and depth == 0:
            return j
    return None


def _is_assignment(tokens: list[Token]) -> bool:
    """An expression statement assigning or incrementing, not a declaration."""
    if not tokens or tokens[0].kind != "ident" and tokens[0].text not in ("*", "++", "--", "("):
        return False
    if tokens[0].text in KEYWORDS:
        return False
    depth = 0
    for k, t in enumerate(tokens):
        if t.kind == "ident" and k > 0 and tokens[k - 1].kind == "ident":
            return False                                     # `type name`: a declaration
        if t.kind != "punct":
            continue
        if t.text in ("(", "["):
            depth += 1
        elif t.text in (")", "]"):
            depth -= 1
        elif depth == 0 and (t.text in ASSIGNMENTS or t.text in ("++", "--")):
            return True
    return False


def _shift_amount(tokens: list[Token], i: int) -> bool:
    """Whether the number at i is a shift amount: after << / >> (and their assignments),
    or the last argument of a call whose name contains `shift`."""
    before = tokens[i - 1] if i > 0 else None
    if before is not None and before.text in ("<<", ">>", "<<=", ">>="):
        return True
    after = tokens[i + 1] if i + 1 < len(tokens) else None
    if before is None or before.text != "," or after is None or after.text != ")":
        return False
    depth = 0
    for j in range(i - 1, -1, -1):
        text = tokens[j].text
        if text == ")":
            depth += 1
        elif text == "(":
            if depth == 0:
                return j > 0 and "shift" in tokens[j - 1].text
            depth -= 1
    return False


def find_mutants(name: str, text: str, operators=OPERATORS) -> list[Mutant]:
    """Every single-site mutant of one C file, in file order."""
    tokens = tokenize(text)
    walker = _Walker(tokens)
    found: list[tuple[str, str, int, int, int, str, str]] = []

    def add(function, operator, token_or_span, original, replacement):
        start, end, line = token_or_span
        found.append((function, operator, line, start, end, original, replacement))

    for i, t in enumerate(tokens):
        function = walker.function[i]
        if t.kind == "string":
            continue
        if t.kind == "punct" and t.text in SWAPS:
            operator, replacement = SWAPS[t.text]
            binary = t.text not in ("+", "-") or _is_operand_end(tokens[i - 1] if i else None)
            if binary and function:
                add(function, operator, (t.start, t.start + len(t.text), t.line), t.text, replacement)
        if t.kind == "number" and not walker.in_declarator[i]:
            operator = "shift" if _shift_amount(tokens, i) else "constant"
            for replacement in _constant_mutants(t):
                add(function, operator, (t.start, t.start + len(t.text), t.line), t.text, replacement)
        if t.kind == "punct" and t.text in ("<<", ">>") and function and i + 2 < len(tokens) \
                and tokens[i + 1].kind == "ident" and tokens[i + 2].text in (";", ")", ",", "]", "&", "|", "^"):
            amount = tokens[i + 1]
            for sign in ("+", "-"):
                add(function, "shift", (amount.start, amount.start + len(amount.text), amount.line),
                    amount.text, f"({amount.text} {sign} 1u)")
        if walker.statement_start[i] and function:
            end = _statement_end(tokens, i)
            if end is not None and _is_assignment(tokens[i:end]):
                last = tokens[end]
                add(function, "delete", (t.start, last.start + 1, t.line), text[t.start:last.start + 1], ";")
    counters: dict[str, int] = {}
    mutants = []
    for function, operator, line, start, end, original, replacement in found:
        index = counters.get(function, 0)
        counters[function] = index + 1
        if operator in operators:
            mutants.append(Mutant(name, function, index, operator, line, start, end, original, replacement))
    return mutants
