"""Program files: the paper's Scheme format, a versioned JSON format, and text.

* Scheme (``.scm``), exactly as Figure 1 prints a chromosome: a list of 7 lists,
  each a 2-bit string and six 9-bit strings.  ``;`` comment lines may carry the
  stamp (format version, seed, generation, fitness); Figure 1's own text
  round-trips byte for byte.
* JSON (``.json``)::

      {"format": "cga-program", "version": 1,
       "genes": [{"repeat": "11", "codes": ["000000101", ...]}, ...],
       "meta": {"seed": 1, "generation": 350, "fitness": 179912.5}}

* Assembler text (any other suffix, usually ``.txt``): see :mod:`cga.machine.assembly`.

Every reader raises :class:`cga.errors.InputError` naming the file and the line
(or JSON key) that is wrong.  Files are parsed, never evaluated.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from cga.machine.assembly import parse_text, to_text
from cga.errors import InputError, last_line
from cga.files import read_text_file
from cga.machine.isa import CODE_BITS, format_bits
from cga.machine.program import GENE_LENGTH, N_GENES, REPEAT_BITS, Gene, Program
from cga.world.robot import LIGHT_TESTS

__all__ = [
    "FORMAT_VERSION",
    "META_KEYS",
    "check_meta",
    "to_scheme",
    "parse_scheme",
    "parse_scheme_many",
    "to_json",
    "parse_json",
    "load_program",
    "load_program_meta",
    "stamp_words",
]

FORMAT_VERSION = 1

Meta = dict[str, Any]


def _is_count(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_words(v: Any) -> bool:
    return isinstance(v, str) and 0 < len(v) <= 500 and v.isprintable()


#: The keys a program's ``meta`` may hold, each with its check and what it must be.
#: Meta values reach generated code (export headers, stamp lines), so every key is
#: checked and unknown keys are refused: add a key here, in this one place.
META_KEYS: dict[str, tuple[Callable[[Any], bool], str]] = {
    "seed": (_is_count, "a whole number >= 0"),
    "spawn_key": (lambda v: isinstance(v, list) and len(v) <= 16 and all(_is_count(x) for x in v),
                  "a list of at most 16 whole numbers >= 0"),
    "layout": (_is_words, "printable text on one line, 1 to 500 characters"),
    "generation": (_is_count, "a whole number >= 0"),
    "fitness": (_is_number, "a finite number"),
    "key": (lambda v: _is_count(v) and v < 2**64, "a whole number from 0 to 2**64 - 1 (the evaluation's random key)"),
    "light_test": (lambda v: v in LIGHT_TESTS, f"one of {', '.join(LIGHT_TESTS)} (what the light instruction does)"),
}


def check_meta(meta: Any, path: str = "program meta") -> Meta:
    """``meta`` if every key is one of :data:`META_KEYS` and its value passes the
    key's check; else :class:`InputError` naming ``path`` and ``meta.KEY``."""
    if not isinstance(meta, dict):
        raise InputError(path, "key 'meta'", "expected an object")
    for k, v in meta.items():
        if k not in META_KEYS:
            raise InputError(path, f"key {'meta.' + str(k)[:40]!r}", f"unknown key (known: {', '.join(META_KEYS)})")
        check, what = META_KEYS[k]
        if not check(v):
            raise InputError(path, f"key {'meta.' + k!r}", f"expected {what}, got {str(v)[:30]!r}")
    return meta


def stamp_words(meta: Meta | None) -> str:
    """``seed 3, generation 350, fitness 179912.5`` from what ``meta`` holds (checked)."""
    if not meta:
        return ""
    return ", ".join(f"{k} {v}" for k, v in check_meta(meta).items())


# ------------------------------------------------------------------ Scheme
def to_scheme(program: Program, meta: Meta | None = None) -> str:
    """Figure 1's format; with ``meta``, a ``;`` stamp line comes first."""
    rows = []
    for gene in program.genes:
        words = [format_bits(gene.repeat, REPEAT_BITS)] + [format_bits(c) for c in gene.codes]
        rows.append("(" + " ".join(f'"{w}"' for w in words) + ")")
    head = f"; cga-program format {FORMAT_VERSION}, {stamp_words(meta)}\n" if meta else ""
    return head + "(" + "\n".join(rows) + ")\n"


_TOKEN_RE = re.compile(r'\s+|;[^\n]*|\(|\)|"[^"\n]*"|[^\s()";]+|"')


def parse_scheme(text: str, path: str = "<scheme>", first_line: int = 1) -> Program:
    """Read Figure 1's format.

    Args:
        text: the program.
        path: named in errors.
        first_line: line number of the text's first line in its file.

    Raises:
        InputError: naming ``path`` and the line of the first problem.
    """
    tokens: list[tuple[str, int]] = []
    line = first_line
    end = first_line - 1 + last_line(text)  # a final newline starts no line of its own
    for m in _TOKEN_RE.finditer(text):
        tok = m.group(0)
        if tok[0] in " \t\r\n\f\v" or tok[0] == ";":
            line += tok.count("\n")
            continue
        if tok == '"' or (tok[0] not in '()"'):
            raise InputError(path, f"line {line}", f"unexpected {tok[:20]!r} (expected '(' ')' or a quoted bit string)")
        tokens.append((tok, line))
    pos = 0

    def expect(what: str) -> int:
        nonlocal pos
        if pos >= len(tokens):
            raise InputError(path, f"line {min(line, end)}", f"file ends where {what!r} was expected")
        tok, ln = tokens[pos]
        if tok != what:
            raise InputError(path, f"line {ln}", f"expected {what!r}, got {tok[:20]!r}")
        pos += 1
        return ln

    genes: list[Gene] = []
    expect("(")
    while pos < len(tokens) and tokens[pos][0] == "(":
        ln = expect("(")
        words: list[tuple[str, int]] = []
        while pos < len(tokens) and tokens[pos][0].startswith('"'):
            words.append((tokens[pos][0][1:-1], tokens[pos][1]))
            pos += 1
        expect(")")
        if len(words) != 1 + GENE_LENGTH:
            raise InputError(path, f"line {ln}", f"a gene is 1 loop count and {GENE_LENGTH} instructions, got {len(words)} strings")
        (rep, rln), *codes = words
        if len(rep) != REPEAT_BITS or set(rep) - {"0", "1"}:
            raise InputError(path, f"line {rln}", f"loop count must be 2 binary digits, got {rep[:20]!r}")
        values = []
        for word, wln in codes:
            if len(word) != CODE_BITS or set(word) - {"0", "1"}:
                raise InputError(path, f"line {wln}", f"instruction must be 9 binary digits, got {word[:20]!r}")
            values.append(int(word, 2))
        genes.append(Gene(int(rep, 2), tuple(values)))
        if len(genes) > N_GENES:
            raise InputError(path, f"line {ln}", f"a program has {N_GENES} genes, this one has more")
    expect(")")
    if pos != len(tokens):
        raise InputError(path, f"line {tokens[pos][1]}", "text after the end of the program")
    if len(genes) != N_GENES:
        raise InputError(path, f"line {min(line, end)}", f"a program has {N_GENES} genes, this one has {len(genes)}")
    return Program(tuple(genes))


_PROGRAM_START = re.compile(r"^\(\(", re.MULTILINE)


def parse_scheme_many(text: str, path: str = "<scheme>") -> list[Program]:
    """Read several Scheme programs from one file (``best_programs.scm``): each
    starts at a line that begins with ``((``; ``;`` comment lines may stand between."""
    starts = [m.start() for m in _PROGRAM_START.finditer(text)]
    if not starts:
        raise InputError(path, "line 1", "no program found (a program starts with '((')")
    programs = []
    bounds = starts[1:] + [len(text)]
    for begin, end in zip(starts, bounds):
        first = text.count("\n", 0, begin) + 1
        programs.append(parse_scheme(text[begin:end], path, first))
    return programs


# ------------------------------------------------------------------ JSON
def to_json(program: Program, meta: Meta | None = None) -> str:
    """The versioned JSON format, one gene a line."""
    genes = [
        {"repeat": format_bits(g.repeat, REPEAT_BITS), "codes": [format_bits(c) for c in g.codes]}
        for g in program.genes
    ]
    body = ",\n    ".join(json.dumps(g) for g in genes)
    meta_text = json.dumps(check_meta(meta or {}), sort_keys=True, allow_nan=False)
    return (
        f'{{"format": "cga-program", "version": {FORMAT_VERSION},\n'
        f' "genes": [\n    {body}\n ],\n "meta": {meta_text}}}\n'
    )


def _bits(value: Any, width: int, path: str, key: str) -> int:
    if not isinstance(value, str) or len(value) != width or set(value) - {"0", "1"}:
        raise InputError(path, f"key {key!r}", f"expected a string of {width} binary digits, got {str(value)[:30]!r}")
    return int(value, 2)


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows")


def parse_json(text: str, path: str = "<json>") -> Program:
    """Read the JSON format, rejecting unknown keys and other format versions."""
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise InputError(path, f"line {min(exc.lineno, last_line(text))}", f"not valid JSON: {exc.msg}") from None
    except (ValueError, RecursionError) as exc:
        raise InputError(path, "", f"not valid JSON: {str(exc)[:80]}") from None
    if not isinstance(data, dict):
        raise InputError(path, "", "expected a JSON object at the top")
    if data.get("format") == "cga-run":
        raise InputError(path, "key 'format'", "this is a run record (run.json), not a program: "
                                               "the run's program is best.json beside it")
    unknown = set(data) - {"format", "version", "genes", "meta"}
    if unknown:
        raise InputError(path, f"key {sorted(unknown)[0]!r}", "unknown key")
    if data.get("format") != "cga-program":
        raise InputError(path, "key 'format'", "expected \"cga-program\"")
    if data.get("version") != FORMAT_VERSION:
        raise InputError(path, "key 'version'", f"format version {str(data.get('version'))[:20]} is not supported (expected {FORMAT_VERSION})")
    check_meta(data.get("meta", {}), path)
    genes = data.get("genes")
    if not isinstance(genes, list) or len(genes) != N_GENES:
        raise InputError(path, "key 'genes'", f"expected a list of {N_GENES} genes")
    out = []
    for i, gene in enumerate(genes):
        key = f"genes[{i}]"
        if not isinstance(gene, dict) or set(gene) != {"repeat", "codes"}:
            raise InputError(path, f"key {key!r}", "expected an object with exactly 'repeat' and 'codes'")
        codes = gene["codes"]
        if not isinstance(codes, list) or len(codes) != GENE_LENGTH:
            raise InputError(path, f"key '{key}.codes'", f"expected a list of {GENE_LENGTH} codes")
        out.append(
            Gene(
                _bits(gene["repeat"], REPEAT_BITS, path, f"{key}.repeat"),
                tuple(_bits(c, CODE_BITS, path, f"{key}.codes[{j}]") for j, c in enumerate(codes)),
            )
        )
    return Program(tuple(out))


def load_program(path: str | Path) -> Program:
    """Read a program file; the suffix picks the format (.scm, .json, else text)."""
    text = read_text_file(path)
    suffix = Path(path).suffix.lower()
    name = str(path)
    if suffix == ".scm":
        return parse_scheme(text, name)
    if suffix == ".json":
        return parse_json(text, name)
    return parse_text(text, name)


#: Where a stamp's key begins: the start of its words or ``, `` before a key of :data:`META_KEYS`.
_STAMP_KEY_RE = re.compile(r"(?:^|, )(" + "|".join(META_KEYS) + r") ")


def parse_stamp(words: str) -> Meta:
    """The ``meta`` a stamp's words (:func:`stamp_words`) give back: every key's
    value runs to the next key, so a layout (``paper-2``, ``maze.toml``) is read
    whole; numbers that do not read as numbers are left out, as is the spawn key; the
    light test (``light_test plain``) is kept when it names one of :data:`LIGHT_TESTS`."""
    marks = list(_STAMP_KEY_RE.finditer(words))
    meta: Meta = {}
    for m, after in zip(marks, [*marks[1:], None]):
        key, value = m.group(1), words[m.end(): after.start() if after else len(words)].strip()
        if key == "layout":
            if value:
                meta[key] = value
            continue
        if key == "light_test":
            if value in LIGHT_TESTS:
                meta[key] = value
            continue
        try:
            if key in ("seed", "generation", "key"):
                meta[key] = int(value)
            elif key == "fitness":
                meta[key] = float(value)
        except ValueError:
            continue
    return meta


def load_program_meta(path: str | Path) -> tuple[Program, Meta]:
    """A program file and what it says of itself: JSON's ``meta``, or the stamp line
    (``; cga-program format 1, seed 1, ...``) of a Scheme or text file
    (:func:`parse_stamp`).  An unstamped file gives ``{}``."""
    program = load_program(path)
    text = read_text_file(path)
    if Path(path).suffix.lower() == ".json":
        return program, json.loads(text).get("meta", {})  # checked by parse_json
    first = text.lstrip().split("\n", 1)[0]
    stamp = re.match(r"(?:;|//)\s*cga[- ]program,? format \d+, ", first)
    return program, parse_stamp(first[stamp.end():].rstrip()) if stamp else {}


def save_formats(program: Program, meta: Meta | None = None) -> dict[str, str]:
    """The three renderings of a program, by file suffix."""
    return {
        ".scm": to_scheme(program, meta),
        ".json": to_json(program, meta),
        ".txt": to_text(program, stamp_words(meta)),
    }
