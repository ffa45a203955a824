"""Services stop within 2 s of SIGTERM / SIGINT and announce themselves by liveliness."""

from __future__ import annotations

import signal
import time

import pytest

from shared.bus.lifecycle import alive_services, wait_for_services


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_recorder_exits_within_2s_and_its_token_goes(procs, env, bus, hub, tmp_path, sig):
    recorder = procs.spawn(
        ["-m", "services.recorder", "--out", str(tmp_path / "r.mcap")], env, "recorder"
    )
    assert wait_for_services(bus, ["recorder"], timeout_s=20), procs.log("recorder")
    took = recorder.stop(sig)
    assert recorder.returncode == 0, procs.log("recorder")
    assert took < 2.0, f"took {took:.2f} s"
    deadline = time.monotonic() + 5
    while "recorder" in alive_services(bus) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert "recorder" not in alive_services(bus)
    assert (tmp_path / "r.mcap").stat().st_size > 0


def test_hub_exits_within_2s(procs, env, bus, hub):
    (hub_proc,) = procs.running
    took = hub_proc.stop()
    assert hub_proc.returncode == 0 and took < 2.0, procs.log("hub")


def test_a_stuck_service_is_still_ended_within_2s(procs, env, bus, hub):
    stuck = procs.spawn(["-m", "tests.support.peer", "stuck"], env, "stuck")
    assert wait_for_services(bus, ["stuck"], timeout_s=20), procs.log("stuck")
    took = stuck.stop()
    assert took < 2.5, f"took {took:.2f} s"  # watchdog at 1.8 s, then a hard exit
    assert stuck.returncode != 0
    assert "did not stop" in procs.log("stuck")
