"""`attractor bench report`: the committed results pages are what their JSON renders, and
the renderers on tiny JSON."""

import re
from pathlib import Path

from shared.bench.results import dmp, scaling
from shared.bench.results.data import Results, load
from shared.bench.results.markdown import num, table
from shared.bench.results.pages import differing, render_all
from shared.bench.results.source import provenance
from shared.cli.main import main

REPO = Path(__file__).resolve().parents[2]
RESULTS = REPO / "docs" / "results"


def test_the_committed_pages_are_what_the_data_renders():
    pages = render_all(load(RESULTS / "data"))
    assert differing(RESULTS, pages) == [], "run `attractor bench report` and commit the pages"
    assert {p.name for p in RESULTS.glob("*.md")} == set(pages)  # no page left behind


def test_every_file_a_page_links_exists():
    pages = render_all(load(RESULTS / "data"))
    for name, text in pages.items():
        for target in re.findall(r"\]\(([^)#]+)\)", text):
            # summary.md's links are from the repository's root (it is for README.md)
            base = REPO if name == "summary.md" else RESULTS
            assert (base / target).is_file(), f"{name} links {target}"


def _runtime(points: list[dict]) -> dict:
    return {
        "scaling": {
            "arm": "icub",
            "seconds_per_point": 8.0,
            "max_robots_at_50hz": 1,
            "max_robots_at_50hz_without_batching": 0,
            "max_robots_compute_p50_under_period": 100,
            "max_robots_compute_p50_under_period_without_batching": 1,
            "points": points,
        },
        "machine": {
            "cpu": "Test CPU",
            "cores": 2,
            "load_average_before": [0.5, 0.4, 0.3],
            "load_average_after": [1.25, 1.0, 0.9],
            "nice": 0,
        },
        "code": {"commit": "0123456789abcdef", "shared_ds_dirty": False},
        "quick": False,
    }


def _point(robots: int, batch: bool, compute_p50: float, missed: int) -> dict:
    return {
        "robots": robots,
        "batch": batch,
        "ticks": 400 - missed,
        "missed": missed,
        "compute_p50_ms": compute_p50,
        "compute_p99_ms": 2 * compute_p50,
        "lateness_p99_ms": 0.5,
        "running": robots,
        "holds_50hz": missed == 0,
    }


def test_the_scaling_page_of_a_tiny_run():
    result = _runtime(
        [
            _point(1, True, 1.0, 0),
            _point(100, True, 10.0, 4),
            _point(1, False, 1.5, 0),
            _point(100, False, 40.0, 200),
        ]
    )
    page = scaling.render(Results({"runtime": result}))
    assert page.startswith("# Scaling: robots per process\n")
    assert (
        "| 1 | 1 / 2 ms, 0.5 ms, 0 of 400 | yes | 1.5 / 3 ms, 0.5 ms, 0 of 400 | yes | 1.5x |"
        in page
    )
    assert (
        "| 100 | 10 / 20 ms, 0.5 ms, 4 of 400 | no | 40 / 80 ms, 0.5 ms, 200 of 400 | no | 4x |"
        in page
    )
    assert "| 100 robots at 50 Hz in one process | median tick 10 ms, p99 20 ms;" in page
    assert "4 of 400 ticks missed | missed |" in page
    source = (
        "Source: [`data/runtime.json`](data/runtime.json), commit `0123456`, date not recorded,"
        " machine: 2 cores, Test CPU, load average 0.5 before / 1.2 after (1 min)."
    )
    assert source in page
    assert "Reproduce: `attractor bench runtime --json docs/results/data/runtime.json`" in page
    assert "](../img/runtime/scaling_quiet.png)" in page
    headline = scaling.headline(Results({"runtime": result}))
    assert headline == (
        "most robots holding 50 Hz in one process: 1 batched, 0 one by one;"
        " 100 robots: median tick 10 ms, 4 of 400 ticks missed"
    )


def test_the_dmp_scenarios_of_a_tiny_bench_dmp_run():
    per = {"ours": {"dtw": 1.5, "hausdorff": 0.25}, "dmp": {"dtw": 3.0, "hausdorff": 0.5}}
    dataset = {
        "title": "(a) a tiny data set",
        "n_train": 2,
        "dmp_demonstration": 1,
        "extent": 10.0,
        "tolerance": 0.1,
        "fit": {"ours": {"seconds": 0.1, "k": 2, "passed": True, "failure": None}},
        "scenarios": {
            "generalise_0": {name: {"case": "start at 95 deg", **m} for name, m in per.items()}
        },
        "dmp_vs_movement_primitives_max_gap_over_extent": {},
    }
    result = {"benchmark": "dmp", "wall_seconds": 12.0, "code_version": {}, "datasets": [dataset]}
    block = dmp.scenarios(result, dataset).markdown()
    assert block.startswith("## (a) a tiny data set\n\n| scenario | metric | ours | dmp |")
    assert "| start at 95 deg | dtw | 1.5 | 3 |" in block
    assert "| start at 95 deg | hausdorff | 0.25 | 0.5 |" in block
    assert "Ours K=2 on 2 demonstrations (its checks passed); the DMP on demonstration 1" in block
    assert (
        "commit not recorded, date not recorded, machine not recorded, the run took 12 s" in block
    )


def test_a_page_without_its_data_says_which_file_and_command():
    page = dmp.render(Results({}))
    assert "No `data/dmp.json` is kept" in page
    assert "`attractor bench dmp --json docs/results/data/dmp.json`" in page
    assert "No `data/tasks.json` is kept" in page


def test_provenance_names_what_the_json_did_not_record():
    line = provenance({"code_version": {"commit": "abcdef0123", "shared_ds_dirty": True}}, "x")
    assert line == (
        "Source: [`data/x.json`](data/x.json), commit `abcdef0` (the learning core had"
        " uncommitted changes), date not recorded, machine not recorded."
    )


def test_tables_and_numbers():
    assert table(["a", "b"], [["1", "x|y"]]) == "| a | b |\n|---|---|\n| 1 | x\\|y |"
    assert (num(0.0001234), num(1234.5), num(3.14159), num(None)) == (
        "1.2e-04",
        "1234",
        "3.14",
        "-",
    )
    try:
        table(["a"], [["1", "2"]])
    except ValueError as error:
        assert "2 cells under 1 headings" in str(error)
    else:
        raise AssertionError("a row longer than the head was accepted")


def test_check_passes_on_fresh_pages_and_fails_on_an_edited_one(tmp_path, capsys):
    data = str(RESULTS / "data")
    assert main(["bench", "report", "--data", data, "--out", str(tmp_path)]) == 0
    assert main(["bench", "report", "--data", data, "--out", str(tmp_path), "--check"]) == 0
    page = tmp_path / "loop.md"
    page.write_text(page.read_text().replace("met", "MET", 1))
    capsys.readouterr()
    assert main(["bench", "report", "--data", data, "--out", str(tmp_path), "--check"]) == 1
    captured = capsys.readouterr()
    assert "loop.md" in captured.err and "+++ rendered" in captured.out


def test_bad_folders_and_bad_json_are_refused_in_one_line(tmp_path, capsys):
    assert main(["bench", "report", "--data", str(tmp_path / "none")]) == 2
    assert "--data" in capsys.readouterr().err
    (tmp_path / "lasa.json").write_text("{not json")
    assert main(["bench", "report", "--data", str(tmp_path), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "lasa.json: not JSON" in err and "Traceback" not in err
    (tmp_path / "lasa.json").unlink()
    (tmp_path / "out").write_text("a file")
    assert main(["bench", "report", "--data", str(tmp_path), "--out", str(tmp_path / "out")]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_a_bench_records_when_and_where_it_ran_for_the_provenance_line() -> None:
    from shared.bench.provenance import run_on
    from shared.bench.results.source import provenance

    line = provenance({"code_version": {"commit": "abc1234"}, **run_on()}, "lasa")
    assert "date not recorded" not in line and "machine not recorded" not in line
    assert "cores" in line and "run on 20" in line
