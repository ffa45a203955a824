"""`attractor bench soak`'s judgement on small inputs: the memory bound, the loop's
reference, the recording's checks on real MCAP files, the page on tiny JSON. (The bench
itself runs the whole stack for minutes: `attractor bench soak --quick` smoke-runs it.)"""

from shared.bench.results import soak as page
from shared.bench.results.data import Results
from shared.bench.soak.main import judge
from shared.bench.soak.memory import GROWTH_MB_PER_H, _service
from shared.bench.soak.recording import check_recording
from tests.support.recordings import record_joint_states

NAMES = ["j1", "j2"]
S = 1_000_000_000


def test_flat_memory_is_within_the_bound_and_steady_growth_is_not():
    times = [float(t) for t in range(0, 600, 5)]
    flat = _service(times, [100.0 + (t % 2) * 0.1 for t in range(len(times))], 60.0, [7])
    assert flat["pass"] is True and abs(flat["growth_mb_per_h"]) < 5
    assert flat["start_mb"] == 100.0 and flat["max_mb"] == 100.1
    # 1 MB a minute after the warm-up: 60 MB/h, beyond the bound
    leak = _service(times, [100.0 + t / 60 for t in times], 60.0, [7])
    assert leak["pass"] is False and leak["growth_mb_per_h"] > GROWTH_MB_PER_H
    assert round(leak["growth_mb_per_h"]) == 60
    restarted = _service(times, [100.0] * len(times), 60.0, [7, 9])
    assert restarted["pass"] is None and "2 processes" in restarted["note"]
    assert _service(times[:2], [1.0, 1.0], 0.0, [7])["pass"] is None


def _phase(ticks: int, missed: int) -> dict:
    return {
        "error": None,
        "loop": {"ticks": ticks, "missed": missed, "missed_share": missed / (ticks + missed)},
        "memory": {"bus": {"pass": True}},
        "recording": {"pass": True},
    }


def test_the_lockstep_phase_is_held_to_the_realtime_share_of_missed_ticks():
    result = {"phases": {"lockstep": _phase(10_000, 5), "realtime": _phase(1000, 5)}}
    judge(result)
    realtime, lockstep = result["phases"]["realtime"], result["phases"]["lockstep"]
    assert realtime["loop"]["pass"] is False  # 0.5 % against the 0.1 % bound
    assert lockstep["loop"]["missed_bound_share"] == realtime["loop"]["missed_share"]
    assert lockstep["loop"]["pass"] is True and result["pass"] is False


def test_a_whole_recording_passes_and_a_cut_or_gapped_one_does_not(tmp_path):
    ok = record_joint_states(tmp_path / "ok.mcap", "katana", NAMES, [[0.0, 0.0]] * 200, S // 50)
    window = (0, 10 * S)
    stopped = S + 199 * S // 50
    good = check_recording(ok, "katana", window, stopped)
    assert good["pass"] and good["readable"] and good["messages"] == 200
    assert good["state"]["count"] == 200 and good["state"]["max_gap_s"] == 0.02
    assert good["last_message_from_stop_s"] == 0.0

    cut = tmp_path / "cut.mcap"
    cut.write_bytes(ok.read_bytes()[: ok.stat().st_size // 2])
    damaged = check_recording(cut, "katana", window, stopped)
    assert not damaged["readable"] and not damaged["pass"] and damaged["error"]

    slow = record_joint_states(tmp_path / "gap.mcap", "katana", NAMES, [[0.0, 0.0]] * 20, S // 5)
    gapped = check_recording(slow, "katana", window, S + 19 * S // 5)
    assert gapped["state"]["gaps_over_bound"] == 19 and not gapped["pass"]
    assert check_recording(tmp_path / "none.mcap", "katana", window, stopped)["pass"] is False


def test_the_page_renders_a_phase_that_could_not_be_measured():
    assert "No `data/soak.json`" in page.render(Results())
    assert page.headline(Results()) is None
    phase = _phase(1000, 0) | {"error": "PhaseError: not within 180 s", "seconds": 12.0}
    phase["memory"] = {"bus": {"pass": None, "note": "fewer than 3 samples after the warm-up"}}
    phase["recording"] = {"path": "soak-realtime.mcap", "error": "no file", "pass": False}
    result = {
        "options": {"sample_s": 5.0, "warm_up_s": 60.0},
        "bounds": {
            "growth_mb_per_h": 20.0,
            "growth_share": 0.1,
            "missed_share": 0.001,
            "state_gap_s": 0.1,
            "clock_missing_steps": 0,
            "last_message_s": 5.0,
        },
        "phases": {"realtime": phase},
    }
    judge(result)
    text = page.render(Results({"soak": result}))
    assert "stopped short: PhaseError" in text and "not judged" in text
    assert "**not every bound held**" in text
    assert "0 of 1 services" in page.headline(Results({"soak": result}))
