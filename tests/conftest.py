"""Shared fixtures. Real logs are read in place from ../shared/data (never copied)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("MATCHLAB_SHARED", REPO.parent / "shared"))
RCG_DIR = SHARED / "data" / "rcg"
VISION_DIR = SHARED / "data" / "vision"
REFERENCE_DIR = SHARED / "reference"


def _need(path: Path) -> Path:
    if not path.exists():
        pytest.skip(f"shared data not found at {path} (set MATCHLAB_SHARED to the shared/ folder)")
    return path


@pytest.fixture(scope="session")
def shared_rcg_dir() -> Path:
    return _need(RCG_DIR)


@pytest.fixture(scope="session")
def shared_rcg(shared_rcg_dir: Path) -> list[Path]:
    """Every real RoboCup 2D game log in ../shared/data/rcg, sorted by name."""
    files = sorted(shared_rcg_dir.glob("*.rcg.gz"))
    if not files:
        pytest.skip(f"no .rcg.gz logs in {shared_rcg_dir}")
    return files


@pytest.fixture(scope="session")
def vision_dir() -> Path:
    """../shared/data/vision: packets captured from FIRASim and grSim (see its README)."""
    return _need(VISION_DIR)


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    return _need(REFERENCE_DIR)


def rcg_readme_table() -> dict[str, dict]:
    """The per-file facts of shared/data/rcg/README.md (the data's own documentation)."""
    readme = RCG_DIR / "README.md"
    if not readme.exists():
        pytest.skip(f"shared data not found at {readme}")
    rows = {}
    for line in readme.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 10 or not cells[0].endswith(".rcg.gz"):
            continue
        left, right = cells[2], cells[3]
        ls, rs = (int(x) for x in cells[4].split("-"))
        rows[cells[0]] = {
            "format": cells[1], "left": left.split(" (")[0], "right": right.split(" (")[0],
            "left_players": int(left.split("(")[1].rstrip(")")), "right_players": int(right.split("(")[1].rstrip(")")),
            "score": (ls, rs), "show_lines": int(cells[6]), "distinct_cycles": int(cells[7]),
            "last_cycle": int(cells[8]),
        }
    return rows


@pytest.fixture(scope="session")
def rcg_facts(shared_rcg) -> dict[str, dict]:
    return rcg_readme_table()


@pytest.fixture()
def sqlite_url(tmp_path) -> str:
    return f"sqlite:///{tmp_path / 'matchlab.sqlite'}"


def _pg_bin() -> Path | None:
    import glob

    found = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"))
    return Path(found[-1]).parent if found else None


@pytest.fixture(scope="session")
def postgres_url() -> str:
    """A real PostgreSQL: MATCHLAB_TEST_POSTGRES_URL if set, else a private throwaway cluster
    started from the Debian binaries on a free loopback port (as user postgres when root)."""
    import getpass
    import shutil
    import socket
    import subprocess

    given = os.environ.get("MATCHLAB_TEST_POSTGRES_URL")
    if given:
        yield given
        return
    bindir = _pg_bin()
    if bindir is None:
        pytest.skip("PostgreSQL server binaries not installed (apt-get install postgresql; `make test` does it)")
    import tempfile

    # pytest's own temp dirs are private to root; the postgres user needs its own directory.
    base = Path(tempfile.mkdtemp(prefix="matchlab-pg-"))
    data = base / "data"
    as_root = os.geteuid() == 0
    user = "postgres" if as_root else getpass.getuser()
    prefix = ["runuser", "-u", "postgres", "--"] if as_root else []
    if as_root:
        if shutil.which("runuser") is None:
            pytest.skip("running as root without runuser; cannot start PostgreSQL")
        shutil.chown(base, user="postgres")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    subprocess.run(prefix + [str(bindir / "initdb"), "-D", str(data), "-U", user, "-A", "trust", "--no-sync"],
                   check=True, capture_output=True)
    log = base / "log"
    subprocess.run(prefix + [str(bindir / "pg_ctl"), "-D", str(data), "-l", str(log), "-w", "-o",
                             f"-k {base} -p {port} -c listen_addresses=127.0.0.1 -c fsync=off", "start"],
                   check=True, capture_output=True)
    try:
        subprocess.run(prefix + [str(bindir / "createdb"), "-h", "127.0.0.1", "-p", str(port), "-U", user, "matchlab"],
                       check=True, capture_output=True)
        yield f"postgresql+psycopg://{user}@127.0.0.1:{port}/matchlab"
    finally:
        subprocess.run(prefix + [str(bindir / "pg_ctl"), "-D", str(data), "-m", "fast", "stop"], capture_output=True)
        shutil.rmtree(base, ignore_errors=True)


@pytest.fixture(scope="session")
def shared_matches(shared_rcg) -> dict:
    """Every shared log parsed once per test session: {file name: Match}."""
    from matchlab.io import read_match

    return {p.name: read_match(p) for p in shared_rcg}
