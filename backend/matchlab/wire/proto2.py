"""Parsing a proto2 datagram (SSL-Vision, grSim): bytes that do not decode, or that lack a
required field, are one :class:`~matchlab.wire.WireError` naming the message."""

from __future__ import annotations

from google.protobuf.message import DecodeError

from matchlab.wire import WireError


def parse(cls, data: bytes, what: str):
    """A ``cls`` message from ``data``; upb accepts a packet without its required fields, so
    they are checked here."""
    msg = cls()
    try:
        msg.ParseFromString(bytes(data))
    except (DecodeError, ValueError, TypeError) as exc:
        raise WireError(f"not {what} ({len(data)} bytes): {exc}") from None
    if not msg.IsInitialized():
        raise WireError(f"not {what} ({len(data)} bytes): missing {', '.join(msg.FindInitializationErrors())}")
    return msg
