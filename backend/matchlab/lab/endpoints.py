"""Where vision comes from and where commands go, written as URLs (the CLI's and the page's form).

Vision: ``fira://224.0.0.1:10002`` (FIRASim ``Environment``), ``ssl://224.5.23.2:10006``
(SSL-Vision ``SSL_WrapperPacket``), ``grsim://224.5.23.2:10020`` (the same on grSim's port). A
multicast group is joined on ``?interface=ADDR`` (default 127.0.0.1, safe by default); any
other address is bound as unicast (``fira://127.0.0.1:10002``); ``0.0.0.0`` (every interface) and
system ports are refused.

Radio: ``serial:///dev/ttyUSB0?baud=115200`` (the frame of :mod:`.radio`), ``fira://HOST:PORT``
(FIRASim ``Packet``, wheel rad/s), ``grsim://HOST:PORT`` (``grSim_Packet``); one unicast host:
multicast, broadcast and unspecified addresses are refused.
"""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass, field
from urllib.parse import parse_qsl, urlsplit

from matchlab.lab import LabError
from matchlab.wire import fira, grsim, ssl

VISION_SCHEMES = {"fira": (fira.VISION_GROUP, fira.VISION_PORT), "ssl": (ssl.VISION_GROUP, ssl.VISION_PORT),
                  "grsim": (ssl.VISION_GROUP, ssl.GRSIM_VISION_PORT)}
RADIO_SCHEMES = {"serial": None, "fira": ("127.0.0.1", fira.COMMAND_PORT), "grsim": ("127.0.0.1", grsim.COMMAND_PORT)}


@dataclass(frozen=True)
class Endpoint:
    scheme: str
    host: str = ""
    port: int = 0
    path: str = ""
    params: dict[str, str] = field(default_factory=dict)

    @property
    def multicast(self) -> bool:
        try:
            return ipaddress.ip_address(self.host).is_multicast
        except ValueError:
            return False

    def url(self) -> str:
        query = "&".join(f"{k}={v}" for k, v in sorted(self.params.items()))
        base = f"{self.scheme}://{self.path}" if self.scheme == "serial" else f"{self.scheme}://{self.host}:{self.port}"
        return base + (f"?{query}" if query else "")


def _split(text: str, schemes: dict, what: str) -> Endpoint:
    text = str(text or "").strip()
    parts = urlsplit(text)
    scheme = parts.scheme.lower()
    if scheme not in schemes:
        raise LabError(f"{what} {text!r}: expected one of {', '.join(f'{s}://' for s in schemes)}")
    params = dict(parse_qsl(parts.query))
    if scheme == "serial":
        path = (parts.netloc + parts.path) or ""
        if not path:
            raise LabError(f"{what} {text!r}: serial:// needs a device, e.g. serial:///dev/ttyUSB0")
        return Endpoint("serial", path=path, params=params)
    host_default, port_default = schemes[scheme]
    try:
        port = parts.port
    except ValueError:
        raise LabError(f"{what} {text!r}: the port must be a number 0-65535") from None
    host = parts.hostname or host_default
    try:
        ipaddress.ip_address(host)
    except ValueError:
        raise LabError(f"{what} {text!r}: {host!r} is not an IPv4 address") from None
    return Endpoint(scheme, host, port_default if port is None else port, params=params)


def _broadcast(host: str) -> bool:
    """0.0.0.0, 255.255.255.255 or an address ending in .255 (a /24's broadcast, the usual lab
    network; a host numbered .255 in a wider network is rare enough to refuse)."""
    addr = ipaddress.ip_address(host)
    return addr.is_unspecified or host.endswith(".255")


def vision_endpoint(text: str) -> Endpoint:
    ep = _split(text, VISION_SCHEMES, "vision")
    addr = ipaddress.ip_address(ep.host)
    if addr.is_unspecified or str(addr) == "255.255.255.255":
        raise LabError(f"vision {text!r}: listen on one address (a multicast group, 127.0.0.1 or this machine's "
                       "address on the vision network), not on every interface: anyone on it could feed the lab")
    if 0 < ep.port < 1024:
        raise LabError(f"vision {text!r}: port {ep.port} is a system port, not a vision port (1024-65535)")
    iface = ep.params.get("interface", "127.0.0.1")
    try:
        ipaddress.ip_address(iface)
    except ValueError:
        raise LabError(f"vision {text!r}: interface {iface!r} is not an IPv4 address") from None
    return ep


def radio_endpoint(text: str) -> Endpoint:
    ep = _split(text, RADIO_SCHEMES, "radio")
    if ep.scheme == "serial":
        baud = ep.params.get("baud", "115200")
        if not baud.isdigit() or not 1200 <= int(baud) <= 4_000_000:
            raise LabError(f"radio {text!r}: baud must be a number 1200-4000000")
    elif ep.port == 0 or ep.multicast or _broadcast(ep.host):
        raise LabError(f"radio {text!r}: commands go to one unicast HOST:PORT (not a multicast, broadcast or "
                       "unspecified address: every robot program on the network would take them)")
    return ep
