"""Lab sessions as stored matches: the files the lab's recorder wrote (:mod:`matchlab.lab.record`)
read back and stored like an upload, then removed. The lab writes, this layer stores: the lab
never opens the database.

A finished part (``*.jsonl``) is stored when its session ends; a part a crash left
(``*.partial.jsonl``, its writer's process gone) at the next start, up to its last complete line.
"""

from __future__ import annotations

import logging
import os
import re
from pathlib import Path

from matchlab.errors import MatchlabError
from matchlab.io import read_match

# The recorder's file names (matchlab.lab.record, which this layer may not import): a part being
# written, or left by a crash, ends in PARTIAL and carries its writer's pid
PARTIAL = ".partial.jsonl"
MIN_FRAMES = 10  # a session shorter than this is not worth a match row

log = logging.getLogger(__name__)
_PID = re.compile(r"-(\d+)-part\d+\.partial\.jsonl$")


def recordings_dir(data_dir: Path) -> Path:
    return Path(data_dir) / "lab" / "sessions"


def store_recording(path: Path, database_url: str) -> dict | None:
    """Store one recorded part as a match and remove its file: ``{"match_id", "created",
    "frames", "name"}``, or None when it is too short to keep (removed all the same)."""
    from matchlab.store import matches
    from matchlab.store.db import upgrade, write_scope

    path = Path(path)
    data = path.read_bytes()
    data = data[: data.rfind(b"\n") + 1]  # a crash may have cut the last line
    name = path.name.replace(PARTIAL, ".jsonl")
    name = re.sub(r"-\d+-part(\d+)\.jsonl$", r"-part\1.jsonl", name)
    if data.count(b"\n") <= 1:
        path.unlink(missing_ok=True)
        return None
    match = read_match(data, name=name)
    if match.n_frames < MIN_FRAMES:
        path.unlink(missing_ok=True)
        return None
    upgrade(database_url)
    blob = match.to_npz_bytes()  # before the write transaction, not inside it
    with write_scope(database_url) as session:
        row, created = matches.add_match(session, match, name=name, blob=blob)
        out = {"match_id": row.id, "created": created, "frames": match.n_frames, "name": name}
    path.unlink(missing_ok=True)
    return out


def _writer_alive(path: Path) -> bool:
    m = _PID.search(path.name)
    if m is None:
        return False
    try:
        os.kill(int(m.group(1)), 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def store_left_behind(data_dir: Path, database_url: str) -> list[dict]:
    """Store every recording a session did not store (a crash, a service killed before it could):
    finished parts and parts whose writer is gone. One dict per file: the stored match, or
    ``{"name", "error"}``."""
    out = []
    folder = recordings_dir(data_dir)
    if not folder.is_dir():
        return out
    for path in sorted(folder.glob("*.jsonl")):
        if path.name.endswith(PARTIAL) and _writer_alive(path):
            continue  # a lab is writing it now
        try:
            stored = store_recording(path, database_url)
        except (MatchlabError, OSError) as exc:
            log.error("lab recording %s not stored: %s", path.name, exc)
            out.append({"name": path.name, "error": str(exc)})
            continue
        if stored is not None:
            out.append(stored)
    return out
