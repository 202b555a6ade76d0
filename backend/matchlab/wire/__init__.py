"""Wire formats of the vision PCs and simulators matchlab talks to (thesis §2.3.1, Fig. 2.15).

One module per protocol family, each a thin encode/decode between protobuf bytes and small frozen
dataclasses, tested against packets captured from the real programs (``shared/data/vision``):

- :mod:`matchlab.wire.fira` -- FIRASim / VSS: vision ``Environment`` and command ``Packet``.
- :mod:`matchlab.wire.ssl` -- SSL-Vision (and grSim's vision): ``SSL_WrapperPacket``, cameras merged.
- :mod:`matchlab.wire.grsim` -- grSim's command ``grSim_Packet``.
- :mod:`matchlab.wire.capture` -- the capture container those packets are stored in.

The vendored ``.proto`` files and their generated code live under ``wire/proto/<family>/``.
Domain packages (``sim/``, ``lab/``) import these modules; the wire never imports them.
"""

from matchlab.errors import MatchlabError


class WireError(MatchlabError):
    """A datagram is not a valid message of the expected protocol."""


__all__ = ["WireError"]
