"""`up --restart on-failure`'s bookkeeping: the back-off per service, and the spec a dead
service is started again with (a restarted recorder writes a new file)."""

from __future__ import annotations

from pathlib import Path

from shared.launch.restart import Backoff, RestartPlan
from shared.launch.services import StackOptions, recorder_spec, restart_spec, stack_services


def test_on_failure_is_a_non_zero_exit_or_a_signal():
    assert RestartPlan.restarts_after(1) and RestartPlan.restarts_after(-9)
    assert not RestartPlan.restarts_after(0)


def test_the_back_off_doubles_from_1_s_to_30_s():
    assert [Backoff().delay_s(n) for n in range(1, 8)] == [1, 2, 4, 8, 16, 30, 30]


def test_a_service_that_keeps_dying_waits_longer_each_time_and_once_per_death():
    plan = RestartPlan()
    assert plan.died("simulator", started_s=0.0, now_s=5.0) == 1.0
    assert plan.due(5.5) == [] and plan.pending()
    assert plan.due(6.0) == ["simulator"] and plan.due(6.0) == []
    assert plan.died("simulator", started_s=6.0, now_s=7.0) == 2.0
    assert plan.died("controller", started_s=0.0, now_s=7.0) == 1.0  # each its own count
    assert plan.due(9.0) == ["simulator", "controller"]
    assert not plan.pending()
    assert plan.restarts() == {"simulator": 2, "controller": 1}


def test_a_healthy_run_starts_the_back_off_again():
    plan = RestartPlan()
    for k in range(4):
        plan.died("tracker", started_s=10.0 * k, now_s=10.0 * k + 1)
    assert plan.failures("tracker") == 4
    assert plan.died("tracker", started_s=100.0, now_s=100.0 + Backoff().healthy_s) == 1.0


def test_a_restarted_recorder_writes_a_new_file_beside_the_first(tmp_path: Path):
    spec = recorder_spec(StackOptions(record=tmp_path / "run.mcap"))
    assert restart_spec(spec).args == ("--out", str(tmp_path / "run-2.mcap"))
    (tmp_path / "run-2.mcap").write_bytes(b"")  # taken: the next name
    assert restart_spec(spec).args == ("--out", str(tmp_path / "run-3.mcap"))
    others = [s for s in stack_services(StackOptions()) if s.command != "recorder"]
    assert all(restart_spec(s) == s for s in others)
