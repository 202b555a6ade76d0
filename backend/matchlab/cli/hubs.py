"""``matchlab hubs``: star-hub analysis of a 0/1 incidence matrix (thesis §4.3.3, Listing 4.8).

``--format jsonl`` (or ``--json``) and ``--format fimi`` stream every maximal hub to stdout, one a
line, while it is mined (:mod:`matchlab.concepts.mining.stream`): memory stays one chunk however
many hubs there are, and a progress bar goes to stderr. ``--format text`` prints Table 4.9's
summary, the largest hub of each support.

The CSV has a header row (``primitive,<variable>,...``) and one row per desirable primitive:
its name, then a 0 or 1 per variable (Table 4.8 is such a file).
"""

from __future__ import annotations

import csv
import io
import sys
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from matchlab.cli.output import command, fail, progress_bar
from matchlab.errors import LogFormatError


def parse_incidence_csv(text: str, source: str = "<incidence>") -> tuple[list[str], list[str], np.ndarray]:
    """CSV text -> (primitive names, variable names, (n, k) bool). Raises LogFormatError naming the line."""
    rows = list(csv.reader(io.StringIO(text)))
    rows = [(i + 1, r) for i, r in enumerate(rows) if any(c.strip() for c in r)]
    if not rows:
        raise LogFormatError("empty file: expected a header 'primitive,<variable>,...'", source=source)
    header_line, header = rows[0]
    variables = [c.strip() for c in header[1:]]
    if not variables or any(not v for v in variables):
        raise LogFormatError("the header must name the primitive column and then every variable", source=source, line=header_line)
    if len(set(variables)) != len(variables):
        raise LogFormatError("a variable is named twice in the header", source=source, line=header_line)
    names, values = [], []
    for line, row in rows[1:]:
        if len(row) != len(header):
            raise LogFormatError(f"expected {len(header)} fields, got {len(row)}", source=source, line=line)
        cells = [c.strip() for c in row[1:]]
        bad = [c for c in cells if c not in ("0", "1")]
        if bad:
            raise LogFormatError(f"incidence values must be 0 or 1, got {bad[0]!r}", source=source, line=line)
        names.append(row[0].strip())
        values.append([c == "1" for c in cells])
    return names, variables, np.array(values, dtype=bool).reshape(len(values), len(variables))


def hubs(
    incidence: Annotated[Path, typer.Option("--incidence", help="CSV: primitive name, then one 0/1 column per variable")],
    min_support: Annotated[int, typer.Option(help="least number of primitives sharing a hub")] = 1,
    min_size: Annotated[int, typer.Option(help="least number of variables in a hub")] = 1,
    max_size: Annotated[int | None, typer.Option(help="most variables in a hub")] = None,
    engine: Annotated[str | None, typer.Option(
        help="c (matchlab's LCM kernel, the default when built), bitset (numpy) or pyfim")] = None,
    fmt: Annotated[str, typer.Option("--format", help="text (Table 4.9's summary), jsonl (one hub a line: "
                                     "variables and support) or fimi ('i j k (support)', 0-based columns)")] = "text",
    json_out: Annotated[bool, typer.Option("--json", help="the same as --format jsonl")] = False,
    show_progress: Annotated[bool, typer.Option("--progress/--no-progress",
                                                help="a progress bar on stderr (when it is a terminal)")] = True,
):
    """Mine all maximal hubs (closed variable sets) of an incidence matrix, streamed as they are found."""
    from matchlab.concepts.mining.closed import DEFAULT_ENGINE
    from matchlab.concepts.mining.stream import FORMATS, largest_per_support, write_closed

    if json_out:
        fmt = "jsonl"
    if fmt not in ("text", *FORMATS):
        fail(f"--format must be text, jsonl or fimi, got {fmt!r}")
    try:
        text = incidence.read_text(encoding="utf-8")
    except OSError as exc:
        fail(f"{incidence}: {exc.strerror or exc}")
    except UnicodeDecodeError:
        fail(f"{incidence}: not a UTF-8 text file")
    _, variables, matrix = parse_incidence_csv(text, source=str(incidence))
    engine = engine or DEFAULT_ENGINE
    if fmt == "text":
        count, largest = largest_per_support(matrix, min_support, min_size=min_size, max_size=max_size, engine=engine)
        typer.echo(f"{count} maximal hubs over {matrix.shape[0]} primitives x {len(variables)} variables")
        for support, cols in largest.items():
            typer.echo(f"  support {support}: largest hub has {len(cols)} variables: "
                       f"{' '.join(variables[j] for j in cols)}")
        return
    out = sys.stdout.buffer
    with progress_bar("mining hubs", enabled=show_progress) as update:
        def report(sets: int, done: int, total: int) -> None:
            update(done / total if total else 0.0, f"{sets:,} hubs written")

        written = write_closed(matrix, out, min_support=min_support, fmt=fmt, variables=variables,
                               min_size=min_size, max_size=max_size, engine=engine, progress=report)
    out.flush()
    if show_progress and sys.stderr.isatty():
        typer.echo(f"{written.sets} maximal hubs ({written.bytes / 1e6:.1f} MB) over {matrix.shape[0]} primitives x "
                   f"{len(variables)} variables", err=True)


def register(app: typer.Typer) -> None:
    command(app, hubs)
