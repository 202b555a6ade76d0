"""Regenerate the committed ``*_pb2.py`` modules from the vendored ``.proto`` files.

Run ``make proto`` or ``python -m matchlab.wire.proto.build [--out DIR]``. It uses the protoc
bundled in the ``grpcio-tools`` wheel (pinned in the ``test`` extra, so the generated code and the
``protobuf`` runtime it checks for stay in step). Files are compiled with the package root as
include path, so generated imports are absolute (``from matchlab.wire.proto.fira import ...``)
and the descriptor pool knows them as ``matchlab/wire/proto/<family>/<name>.proto``, which
cannot clash with another project's copy of the same messages.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

PROTO_DIR = Path(__file__).resolve().parent
PACKAGE_ROOT = PROTO_DIR.parents[2]  # the folder holding the matchlab package


def proto_files() -> list[Path]:
    """Every vendored .proto, relative to the package root, sorted."""
    return sorted(p.relative_to(PACKAGE_ROOT) for p in PROTO_DIR.rglob("*.proto"))


def generate(out: Path | None = None) -> list[Path]:
    """Compile every .proto into ``out`` (default: beside the sources); the written paths."""
    try:
        from grpc_tools import protoc
    except ImportError as exc:  # pragma: no cover - a developer tool
        raise SystemExit("regenerating needs grpcio-tools: pip install -e '.[test]'") from exc
    target = Path(out) if out is not None else PACKAGE_ROOT
    target.mkdir(parents=True, exist_ok=True)
    files = [str(p) for p in proto_files()]
    code = protoc.main(["protoc", f"-I{PACKAGE_ROOT}", f"--python_out={target}", *files])
    if code != 0:
        raise SystemExit(f"protoc failed with exit code {code}")
    return [target / Path(f).with_name(Path(f).stem + "_pb2.py") for f in files]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="write there instead of beside the sources")
    args = parser.parse_args(argv)
    for path in generate(args.out):
        print(path)


if __name__ == "__main__":  # pragma: no cover
    main(sys.argv[1:])
