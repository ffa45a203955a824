"""The lock-step bookkeeping: who is waited for, when waiting stops."""

from __future__ import annotations

from shared.sim.lockstep import Lockstep, issued_at


def test_paused_until_someone_commands_then_waits_for_every_commander():
    gate = Lockstep(["a", "b"])
    gate.begin(0)
    assert gate.paused and not gate.complete
    gate.on_command("a", 0)
    assert gate.complete and gate.commanders == {"a"}
    gate.begin(20)
    gate.on_command("b", 20)
    assert gate.waiting_for == {"a"}
    gate.on_command("a", 0)  # a late answer to an old state does not answer this one
    assert not gate.complete
    gate.on_command("a", 20)
    assert gate.complete


def test_a_silent_commander_is_dropped_and_comes_back_with_its_next_command():
    gate = Lockstep(["a", "b"])
    gate.begin(0)
    gate.on_command("a", 0)
    gate.on_command("b", 0)
    gate.begin(20)
    gate.on_command("a", 20)
    assert gate.give_up() == {"b"} and gate.complete
    gate.begin(40)
    gate.on_command("b", 20)  # back: waited for again from now on
    assert gate.waiting_for == {"a", "b"}


def test_an_unreadable_command_answers_the_current_tick_and_strangers_are_ignored():
    gate = Lockstep(["a"])
    gate.begin(40)
    gate.on_command("z", 40)
    assert gate.paused
    gate.on_command("a", None)
    assert gate.complete


def test_a_command_counts_as_issued_at_the_state_it_answers():
    assert issued_at(20, 60) == 20
    assert issued_at(100, 60) == 60  # a stamp from the future is taken as now
