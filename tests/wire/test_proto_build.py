"""The committed *_pb2.py modules are exactly what `make proto` generates from the vendored .proto."""

from __future__ import annotations

import pytest

from matchlab.wire.proto import build


def test_regenerating_gives_the_committed_code(tmp_path):
    pytest.importorskip("grpc_tools", reason="grpcio-tools (the test extra) regenerates the code")
    written = build.generate(tmp_path)
    assert len(written) == len(build.proto_files()) >= 4
    for path in written:
        committed = build.PACKAGE_ROOT / path.relative_to(tmp_path)
        assert committed.read_bytes() == path.read_bytes(), f"{committed} is stale: run `make proto`"
