"""Tokenising text logs into numbers and word kinds, the hot loop of every text reader.

:func:`scan` returns two parallel arrays over the tokens of a byte buffer (tokens are separated
by whitespace and parentheses; each newline is a token of its own):

- ``values`` (n,) float64: the number, NaN for words and newlines;
- ``kinds`` (n,) uint8: 0 for a number, ``ord('\\n')`` for a newline, the first byte of a word,
  or 0xFF for a token that starts like a number but is not one.

The C kernel (``_scan.c``) does this in one pass; :func:`scan_python` is the reference it is
tested against and the fallback when the extension was not built.
"""

from __future__ import annotations

import re

import numpy as np

try:  # pragma: no cover - which branch runs depends on the build
    from matchlab.io import _scan as _kernel
except ImportError:  # pragma: no cover
    _kernel = None

BAD = 0xFF
NEWLINE = ord("\n")

_TOKEN = re.compile(rb"\n|[^ \t\r\n()]+")
_DECIMAL = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?\Z")
_HEX = re.compile(rb"0[xX][0-9a-fA-F]{1,16}\Z")
_NUMERIC_START = frozenset(b"0123456789-+.")


def scan_python(buf: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Reference tokenizer (slow, obviously correct)."""
    tokens = _TOKEN.findall(buf)
    values = np.full(len(tokens), np.nan)
    kinds = np.zeros(len(tokens), dtype=np.uint8)
    for i, tok in enumerate(tokens):
        c = tok[0]
        if c == NEWLINE:
            kinds[i] = NEWLINE
        elif c in _NUMERIC_START:
            if _HEX.match(tok):
                values[i] = float(int(tok, 16))
            elif _DECIMAL.match(tok):
                values[i] = float(tok)
            else:
                kinds[i] = BAD
        else:
            kinds[i] = c
    return values, kinds


def scan(buf: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Tokenise ``buf`` (see module docstring); uses the C kernel when it is built."""
    if _kernel is None:
        return scan_python(buf)
    raw_values, raw_kinds = _kernel.scan(buf)
    return np.frombuffer(raw_values, dtype=np.float64), np.frombuffer(raw_kinds, dtype=np.uint8)


def has_kernel() -> bool:
    return _kernel is not None
