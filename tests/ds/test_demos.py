import numpy as np
import pytest

from shared.ds import DemoError, Demonstration, load_demos, save_demos
from shared.ds.demos import respace, subsample, trim_rest, validate


def write(tmp_path, text):
    path = tmp_path / "demos.csv"
    path.write_text(text)
    return path


def rows(demo_id, n, d=2, start=0.0):
    return "".join(
        f"{demo_id},{start + 0.1 * i}," + ",".join(str(i + j) for j in range(d)) + "\n"
        for i in range(n)
    )


def test_round_trip_and_differentiated_velocities(tmp_path):
    t = np.linspace(0, 1, 30)
    demos = [Demonstration(t=t, x=np.column_stack([t**2, np.sin(t)]), label=7)]
    save_demos(tmp_path / "d.csv", demos, velocities=False)
    loaded = load_demos(tmp_path / "d.csv")
    assert loaded[0].label == 7 and np.allclose(loaded[0].x, demos[0].x)
    assert np.allclose(loaded[0].velocities, np.gradient(demos[0].x, t, axis=0))
    save_demos(tmp_path / "v.csv", demos)
    assert load_demos(tmp_path / "v.csv")[0].v is not None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty"),
        ("demo,t,x1,x2\n", "no samples"),
        ("demo,t,y1\n1,0,0\n", "no position columns"),
        ("demo,x1,x2\n1,0,0\n", "no 't' column"),
        ("demo,t,x1,x3\n1,0,0,0\n", "x1..x2 are not all present"),
        ("demo,t,x1,x2\n" + rows(1, 5), "demonstration 1 has 5 samples"),
        ("demo,t,x1,x2\n" + rows(1, 20) + "2,0,1\n", "line 22: 3 fields"),
        (
            "demo,t,x1,x2\n" + rows(1, 20) + rows(2, 20).replace("2,0.5,5,6", "2,0.5,nan,6"),
            "demonstration 2 has a NaN",
        ),
        (
            "demo,t,x1,x2\n" + rows(1, 20) + rows(2, 20).replace("2,0.5,5,6", "2,0.5,inf,6"),
            "demonstration 2 has a NaN or infinite",
        ),
        (
            "demo,t,x1,x2\n" + rows(1, 20).replace("1,0.5,", "1,0.1,"),
            "demonstration 1 has non-increasing time stamps",
        ),
        ("demo,t,x1,x2\n1,0,a,b\n", "not a number"),
    ],
)
def test_bad_csv_gets_an_error_naming_the_problem(tmp_path, text, message):
    with pytest.raises(DemoError, match=message):
        load_demos(write(tmp_path, text))


def test_bad_sets_built_in_code():
    good = Demonstration(t=np.arange(20.0), x=np.zeros((20, 2)))
    with pytest.raises(DemoError, match="no demonstrations"):
        validate([])
    with pytest.raises(DemoError, match="demonstration 1 has dimension 3"):
        validate([good, Demonstration(t=np.arange(20.0), x=np.zeros((20, 3)))])
    with pytest.raises(DemoError, match="demonstration 0 is empty"):
        validate([Demonstration(t=np.zeros(0), x=np.zeros((0, 2)))])


def test_subsample_keeps_the_end_point():
    from shared.eval.lasa import load_shape

    d = load_shape("Sshape")[0]
    s = subsample(d, 2)
    assert len(s.t) == 501
    np.testing.assert_array_equal(s.x[:-1], d.x[::2])
    np.testing.assert_array_equal(s.x[-1], d.x[-1])
    np.testing.assert_array_equal(s.v[1], d.v[2])
    with pytest.raises(ValueError):
        subsample(d, 0)


def test_respace_spaces_the_samples_evenly_along_the_path():
    # x = 1 - exp(-t): fast at first, slow near the end, as a motion towards its target.
    t = np.linspace(0.0, 5.0, 501)
    x = np.stack([1 - np.exp(-t), np.zeros_like(t)], axis=1)
    v = np.stack([np.exp(-t), np.zeros_like(t)], axis=1)
    d = Demonstration(t=t, x=x, v=v, label=3)
    even = respace(d, 1.0)
    steps = np.diff(even.x[:, 0])
    assert len(even.t) == len(t) and even.label == 3
    np.testing.assert_allclose(steps, steps.mean(), rtol=0.02)
    np.testing.assert_array_equal(even.x[[0, -1]], x[[0, -1]])
    np.testing.assert_allclose(even.v[:, 0], np.exp(-even.t), atol=1e-4)  # v(t) still holds
    half = respace(d, 0.5)  # between: more samples on the fast part than in time, fewer than even
    first = [np.sum(s.x[:, 0] < 0.5) for s in (d, half, even)]
    assert first[0] < first[1] < first[2]
    assert respace(d, 0.0) is d
    with pytest.raises(ValueError, match="share"):
        respace(d, 1.5)


def test_trim_rest_drops_the_samples_before_the_motion_starts():
    from shared.eval.lasa import load_split

    d = load_split("JShape")[0][0]  # at rest for its first 39 samples
    speed = np.linalg.norm(d.v, axis=1)
    trimmed = trim_rest(Demonstration(t=d.t, x=d.x, label=3), 0.1)
    first = len(d.t) - len(trimmed.t)
    assert 30 < first < len(d.t) // 2
    assert speed[first] >= 0.1 * np.median(speed) > speed[:first].max()
    assert trimmed.label == 3
    np.testing.assert_array_equal(trimmed.x, d.x[first:])
    # The velocities of the full demonstration, not a one-sided difference at the new start.
    full = np.gradient(d.x, d.t, axis=0)
    np.testing.assert_array_equal(trimmed.velocities, full[first:])
    moving = load_split("CShape")[0][0]  # moves from its first sample
    assert len(trim_rest(moving, 0.1).t) == len(moving.t)
    # A short rest is kept when it is no more than `min_share` of the samples.
    assert trim_rest(d, 0.1, min_share=first / len(d.t)) is d
    assert len(trim_rest(d, 0.1, min_share=0.05).t) == len(trimmed.t)
