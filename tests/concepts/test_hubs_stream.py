"""Streaming every maximal hub as text (mining/stream.py, `matchlab hubs --format`)."""

from __future__ import annotations

import io
import json
import os
import pty
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from matchlab.concepts.mining.closed import DEFAULT_ENGINE, mine_hubs
from matchlab.concepts.mining.stream import largest_per_support, write_closed


def _fimi_reference(hubs, columns) -> list[str]:
    at = {v: j for j, v in enumerate(columns)}
    return sorted(" ".join(str(at[v]) for v in h.variables) + f" ({h.support})" for h in hubs)


def test_both_formats_hold_exactly_the_mined_hubs(table_4_8):
    _, variables, matrix = table_4_8
    found = mine_hubs(matrix, 1, variables=variables, relations=["1"] * len(variables))
    out = io.BytesIO()
    w = write_closed(matrix, out, fmt="jsonl", variables=variables)
    lines = out.getvalue().decode().splitlines()
    assert w.sets == len(lines) == 91 and w.bytes == len(out.getvalue())
    assert sorted(map(json.dumps, map(json.loads, lines))) == sorted(
        json.dumps({"variables": list(h.variables), "support": h.support}) for h in found.hubs)
    out = io.BytesIO()
    write_closed(matrix, out, fmt="fimi", variables=variables)
    assert sorted(out.getvalue().decode().splitlines()) == _fimi_reference(found.hubs, variables)


@pytest.mark.parametrize("fmt", ["jsonl", "fimi"])
def test_every_engine_writes_the_same_lines(fmt, table_4_8):
    _, variables, matrix = table_4_8
    got = {}
    for engine in ("c", "bitset", "pyfim"):
        if engine == "c" and DEFAULT_ENGINE != "c":
            continue
        out = io.BytesIO()
        write_closed(matrix, out, fmt=fmt, variables=variables, min_support=2, min_size=3, max_size=12, engine=engine)
        got[engine] = sorted(out.getvalue().splitlines())
    first = next(iter(got.values()))
    assert all(v == first for v in got.values()) and len(first) > 0
    sizes = [len(json.loads(x)["variables"]) if fmt == "jsonl" else len(x.split()) - 1 for x in first]
    assert min(sizes) >= 3 and max(sizes) <= 12


def test_progress_reaches_every_top_level_subtree(table_4_8):
    _, variables, matrix = table_4_8
    seen = []
    write_closed(matrix, io.BytesIO(), fmt="fimi", variables=variables, progress=lambda *a: seen.append(a))
    if DEFAULT_ENGINE == "c":
        sets, done, total = seen[-1]
        assert sets == 91 and done == total > 0
    else:
        assert seen[-1][0] == 91


def test_largest_per_support_is_table_4_9(table_4_8):
    _, variables, matrix = table_4_8
    count, largest = largest_per_support(matrix)
    assert count == 91
    sizes = {s: len(c) for s, c in largest.items()}
    assert sizes == {7: 1, 6: 6, 5: 12, 4: 16, 3: 21, 2: 24, 1: 28}  # thesis Table 4.9
    found = mine_hubs(matrix, 1, variables=variables, relations=["1"] * len(variables))
    assert {s: h.indices for s, h in found.largest_per_support().items()} == largest


def test_cli_streams_to_a_pipe_with_its_progress_on_a_terminal(reference_dir, tmp_path):
    """stdout to a pipe, stderr a real pty: the lines are the hubs, the terminal gets the summary."""
    csv = reference_dir / "table_4_8_incidence.csv"
    master, slave = pty.openpty()
    exe = shutil.which("matchlab", path=str(Path(sys.executable).parent))
    cmd = [exe, "hubs", "--incidence", str(csv), "--format", "fimi"] if exe else \
          [sys.executable, "-m", "matchlab", "hubs", "--incidence", str(csv), "--format", "fimi"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=slave, env=dict(os.environ, COLUMNS="100"))
    os.close(slave)
    stdout, _ = p.communicate(timeout=120)
    chunks = []
    while True:
        try:
            b = os.read(master, 65536)
        except OSError:
            break
        if not b:
            break
        chunks.append(b)
    os.close(master)
    assert p.returncode == 0
    assert len(stdout.decode().splitlines()) == 91 and all(line.endswith(")") for line in stdout.decode().splitlines())
    assert "91 maximal hubs" in b"".join(chunks).decode(errors="replace")
