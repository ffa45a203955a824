"""Hosts of a test's own making: one Linux network namespace per host, each with a veth
cable to one bridge (the switch) in the root namespace, which is on the bridge too (the
test's own session is a host among the others).

    with Network(["hub", "robot", "control"]) as net:
        net["robot"].address            # 10.A.B.2
        net["robot"].run(["attractor", "simulator"])   # `ip netns exec NS attractor ...`
        net.unplug("control") ... net.plug("control")   # its cable at the switch

Names carry this process's pid and a random part (`atb1a2b3c4`, `attractor-1a2b3c4-hub`),
so parallel runs never collide; `Network.close()` removes everything of the run by name,
and a new run first removes what a dead run (its pid gone) left behind. Needs root and
`ip` (iproute2): `unavailable()` says why not, for a skip.
"""

from __future__ import annotations

import ipaddress
import os
import random
import re
import shutil
import subprocess
from dataclasses import dataclass

NETNS_PREFIX = "attractor-"  # + run id + "-" + host
LINK_PREFIXES = ("atb", "atv")  # the bridge, the switch's ends of the cables (+ run id)
RUN_ID = re.compile(r"^([0-9a-f]+)([0-9a-f]{2})$")  # pid in hex, then two random digits


class NetnsError(RuntimeError):
    """An `ip` command failed; the message has its command line and its stderr."""


def unavailable() -> str | None:
    """Why namespaces cannot be made here (not root, no `ip`), or None."""
    if os.geteuid() != 0:
        return "network namespaces need root"
    if shutil.which("ip") is None:
        return "no `ip` command (iproute2)"
    return None


def ip(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    """`ip ARGS`; NetnsError when it fails and `check`."""
    done = subprocess.run(["ip", *args], capture_output=True, text=True, timeout=10)
    if check and done.returncode != 0:
        raise NetnsError(f"ip {' '.join(args)}: {done.stderr.strip() or done.returncode}")
    return done


@dataclass(frozen=True)
class Host:
    name: str  # the test's name for it: "hub"
    netns: str  # its namespace
    address: str  # on the bridge's subnet
    cable: str  # the veth end plugged into the bridge, in the root namespace

    def run(self, argv: list[str]) -> list[str]:
        """The command line that runs `argv` on this host."""
        return ["ip", "netns", "exec", self.netns, *argv]

    def endpoint(self, port: int = 0) -> str:
        """A Zenoh endpoint on this host's address (port 0: a free one)."""
        return f"tcp/{self.address}:{port}"


class Network:
    """The bridge, one namespace per host name (addresses .1, .2, ... in host order, at most 9), the
    root namespace at .254. Use as a context manager: everything goes at the end."""

    def __init__(self, hosts: list[str]) -> None:
        remove_leftovers()
        self.run_id = f"{os.getpid():x}{random.randrange(256):02x}"
        self.bridge = f"atb{self.run_id}"
        self.subnet = _free_subnet()
        self.address = str(self.subnet.network_address + 254)  # the root namespace's
        self.hosts: dict[str, Host] = {}
        try:
            ip("link", "add", self.bridge, "type", "bridge")
            ip("addr", "add", f"{self.address}/24", "dev", self.bridge)
            ip("link", "set", self.bridge, "up")
            for index, name in enumerate(hosts, start=1):
                self.hosts[name] = self._add_host(name, index)
        except BaseException:
            self.close()
            raise

    def _add_host(self, name: str, index: int) -> Host:
        host = Host(
            name=name,
            netns=f"{NETNS_PREFIX}{self.run_id}-{name}",
            address=str(self.subnet.network_address + index),
            cable=f"atv{self.run_id}{index}",
        )
        ip("netns", "add", host.netns)
        ip("link", "add", host.cable, "type", "veth", "peer", "name", "eth0", "netns", host.netns)
        ip("link", "set", host.cable, "master", self.bridge, "up")
        ip("-n", host.netns, "addr", "add", f"{host.address}/24", "dev", "eth0")
        ip("-n", host.netns, "link", "set", "eth0", "up")
        ip("-n", host.netns, "link", "set", "lo", "up")
        return host

    def __getitem__(self, name: str) -> Host:
        return self.hosts[name]

    def __enter__(self) -> Network:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def unplug(self, name: str) -> None:
        """Take the host's cable out at the switch: its link goes down (no carrier)."""
        ip("link", "set", self.hosts[name].cable, "down")

    def plug(self, name: str) -> None:
        ip("link", "set", self.hosts[name].cable, "up")

    def close(self) -> None:
        """Remove every namespace and link of this run (end its processes first: a
        namespace lives on while a process is in it)."""
        remove_run(self.run_id)


def remove_run(run_id: str) -> None:
    """Every namespace and link named after `run_id`, whatever state the run left."""
    for netns in _netns_names():
        if netns.startswith(f"{NETNS_PREFIX}{run_id}-"):
            ip("netns", "del", netns, check=False)  # its eth0 and the cable's other end too
    for link in _link_names():
        if _run_of(link) == run_id:
            ip("link", "del", link, check=False)


def remove_leftovers() -> None:
    """What runs whose process is gone left behind (a test killed by SIGKILL)."""
    runs = {n.removeprefix(NETNS_PREFIX).split("-")[0] for n in _netns_names()}
    runs |= {_run_of(link) for link in _link_names()}
    for run_id in runs:
        match = RUN_ID.match(run_id)
        if match and not _alive(int(match.group(1), 16)):
            remove_run(run_id)


def _run_of(link: str) -> str:
    """The run id in a link's name: `atb` + id, or `atv` + id + the host's digit."""
    return link[3:-1] if link.startswith("atv") else link[3:]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _netns_names() -> list[str]:
    out = ip("netns", "list", check=False).stdout
    return [line.split()[0] for line in out.splitlines() if line.startswith(NETNS_PREFIX)]


def _link_names() -> list[str]:
    out = ip("-o", "link", "show", check=False).stdout
    names = [line.split(":")[1].strip().split("@")[0] for line in out.splitlines() if ":" in line]
    return [n for n in names if n.startswith(LINK_PREFIXES)]


def _free_subnet() -> ipaddress.IPv4Network:
    """A 10.x.y.0/24 that no address or route of the root namespace touches."""
    used = ip("-4", "-o", "addr", "show", check=False).stdout + ip("-4", "route").stdout
    taken = [
        ipaddress.ip_network(m, strict=False)
        for m in re.findall(r"\b(\d+\.\d+\.\d+\.\d+(?:/\d+)?)\b", used)
    ]
    for _ in range(100):
        net = ipaddress.ip_network(f"10.{random.randrange(200, 250)}.{random.randrange(256)}.0/24")
        if not any(net.overlaps(t) for t in taken):
            return net
    raise NetnsError("no free 10.x.y.0/24 subnet")
