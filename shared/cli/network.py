"""Zenoh endpoints and TCP ports, checked before a command opens the bus or a port.

`type=connect_endpoints` / `type=listen_endpoints` (comma-separated) and
`type=hub_endpoint` (one) parse `PROTOCOL/HOST:PORT` as Zenoh does and refuse, with
argparse's one line naming the flag and the value, a missing protocol, an unknown one, a
missing or out-of-range port (0, "any free port", only where one listens).
`check_port_free(where, host, port)` binds the port for a moment: a port another process
listens on, or an address that is not this machine's, is a UsageError naming the flag,
instead of a server that fails once it has started.
"""

from __future__ import annotations

import argparse
import errno
import socket
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from shared.cli.paths import UsageError

# Zenoh's link protocols; those of the first group address HOST:PORT.
IP_PROTOCOLS = ("tcp", "udp", "tls", "quic", "ws")
OTHER_PROTOCOLS = ("unixsock-stream", "unixpipe", "serial", "vsock")


@dataclass(frozen=True)
class Endpoint:
    text: str
    protocol: str
    host: str | None = None  # IP protocols only
    port: int | None = None


def parse_endpoint(text: str, *, any_port: bool) -> Endpoint:
    """`tcp/127.0.0.1:7447` (metadata after `?` or `#` is Zenoh's); ValueError naming the
    problem. `any_port`: port 0 (the system picks one) is allowed, as for a listener."""
    protocol, slash, rest = text.strip().partition("/")
    if not slash or not rest:
        raise ValueError(f"{text!r} is not an endpoint PROTOCOL/ADDRESS (e.g. tcp/127.0.0.1:7447)")
    if protocol not in IP_PROTOCOLS + OTHER_PROTOCOLS:
        known = ", ".join(IP_PROTOCOLS + OTHER_PROTOCOLS)
        raise ValueError(f"{text!r}: unknown protocol {protocol!r}; known protocols: {known}")
    if protocol not in IP_PROTOCOLS:
        return Endpoint(text, protocol)
    address = rest.split("?")[0].split("#")[0]
    host, colon, port_text = address.rpartition(":")
    host = host.removeprefix("[").removesuffix("]")  # [::1]:7447
    if not colon or not host:
        raise ValueError(f"{text!r}: expected {protocol}/HOST:PORT")
    lowest = 0 if any_port else 1
    if not port_text.isdigit() or not lowest <= int(port_text) <= 65535:
        raise ValueError(f"{text!r}: port {port_text!r} is not a port {lowest}-65535")
    return Endpoint(text, protocol, host, int(port_text))


def _endpoint_list(*, any_port: bool) -> Callable[[str], list[str]]:
    def parse(text: str) -> list[str]:
        items = [item.strip() for item in text.split(",") if item.strip()]
        if not items:
            raise argparse.ArgumentTypeError(f"must name at least one endpoint, got {text!r}")
        try:
            return [parse_endpoint(item, any_port=any_port).text for item in items]
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None

    parse.__name__ = "endpoints"
    return parse


connect_endpoints = _endpoint_list(any_port=False)
listen_endpoints = _endpoint_list(any_port=True)


def hub_endpoint(text: str) -> str:
    """The one endpoint a hub listens on: tcp/HOST:PORT, a real port (others connect)."""
    try:
        endpoint = parse_endpoint(text, any_port=False)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    if endpoint.protocol != "tcp":
        raise argparse.ArgumentTypeError(f"{text!r}: the hub listens on tcp/HOST:PORT")
    return endpoint.text


def port_problem(host: str, port: int) -> str | None:
    """Why this machine cannot listen on host:port now (a moment's bind), or None."""
    try:
        family, kind, _, _, address = socket.getaddrinfo(
            host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE
        )[0]
    except socket.gaierror as error:
        return f"{host} is not an address of this machine ({error.strerror})"
    with socket.socket(family, kind) as probe:
        # As the servers do: a port left in TIME_WAIT by a stopped server is free.
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(address)
        except OSError as error:
            if error.errno == errno.EADDRINUSE:
                return f"port {port} on {host} is already in use"
            return f"cannot listen on {host}:{port} ({error.strerror})"
    return None


def check_port_free(where: str, host: str, port: int) -> None:
    """UsageError `WHERE: port P on H is already in use` (or why H:P cannot be bound);
    `where` names the flags and values, e.g. `--host 127.0.0.1 --port 8000`."""
    problem = port_problem(host, port)
    if problem is not None:
        raise UsageError(f"{where}: {problem}")


def check_endpoints_free(flag: str, endpoints: Iterable[str]) -> None:
    """`check_port_free` for each tcp endpoint with a fixed port (0: any, always free)."""
    for text in endpoints:
        endpoint = parse_endpoint(text, any_port=True)
        if endpoint.protocol == "tcp" and endpoint.port:
            check_port_free(f"{flag} {text}", endpoint.host, endpoint.port)
