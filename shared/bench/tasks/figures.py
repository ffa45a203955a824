"""The figures of `attractor bench tasks` (matplotlib, Agg), small enough for the README."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from shared.bench.provenance import save_png


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    save_png(fig, path, dpi=90)


def _speed(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    if len(t) < 2:
        return np.zeros(len(t))
    return np.linalg.norm(np.gradient(x, t, axis=0), axis=1)


def learning_figure(
    path: Path,
    task: str,
    demos: Sequence[np.ndarray],
    demo_times: Sequence[np.ndarray],
    reproductions: Sequence,
    goal: np.ndarray,
) -> None:
    """Demonstrations (dashed) and the closed loop from their starts (solid): the path in
    3-D and the speed over time."""
    plt = _pyplot()
    fig = plt.figure(figsize=(10, 4.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    speed = fig.add_subplot(1, 2, 2)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (demo, t_demo, rep) in enumerate(zip(demos, demo_times, reproductions, strict=True)):
        c = colours[k % len(colours)]
        ax.plot(*demo.T, "--", color=c, lw=1, alpha=0.7)
        ax.plot(*rep.x.T, "-", color=c, lw=1.6)
        speed.plot(t_demo, _speed(t_demo, demo), "--", color=c, lw=1, alpha=0.7)
        speed.plot(rep.t, _speed(rep.t, rep.x), "-", color=c, lw=1.4)
    ax.scatter(*goal, color="k", marker="*", s=80)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"{task}: demonstrations (dashed), closed loop (solid)", fontsize=9)
    speed.set_xlabel("time (s)")
    speed.set_ylabel("end-effector speed (m/s)")
    speed.set_title("speed profiles", fontsize=9)
    fig.tight_layout()
    _save(fig, path)


def grid_figure(
    path: Path,
    task: str,
    starts: np.ndarray,
    reached: np.ndarray,
    times: np.ndarray,
    demo_starts: np.ndarray,
    demos: Sequence[np.ndarray],
    goal: np.ndarray,
    tolerance_mm: float,
) -> None:
    """The grid of starts on its plane (x, y), coloured by time to target; a red cross
    where the target was not reached; the demonstrations' starts and their region."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.6, 4.8))
    ok = np.asarray(reached, dtype=bool)
    if ok.any():
        points = ax.scatter(
            starts[ok, 0], starts[ok, 1], c=np.asarray(times)[ok], cmap="viridis", s=40
        )
        fig.colorbar(points, ax=ax, label=f"time to within {tolerance_mm:g} mm (s)")
    if (~ok).any():
        ax.scatter(
            starts[~ok, 0], starts[~ok, 1], marker="x", color="red", s=50, label="not reached"
        )
    lo, hi = demo_starts[:, :2].min(axis=0), demo_starts[:, :2].max(axis=0)
    ax.add_patch(
        plt.Rectangle(
            lo,
            *(hi - lo),
            fill=False,
            ec="magenta",
            lw=1.5,
            ls="--",
            label="demonstrations' starts",
        )
    )
    for demo in demos:
        ax.plot(demo[:, 0], demo[:, 1], color="magenta", lw=0.8, alpha=0.6)
    ax.scatter(demo_starts[:, 0], demo_starts[:, 1], marker="s", color="magenta", s=30)
    ax.scatter(goal[0], goal[1], marker="*", color="k", s=120, label="goal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    n = len(starts)
    ax.set_title(
        f"{task}: {int(ok.sum())}/{n} starts at z = {starts[0, 2]:.3f} m reach the goal", fontsize=9
    )
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    _save(fig, path)


def shifts_figure(
    path: Path,
    task: str,
    rep,
    goals: np.ndarray,
    onsets: Sequence[float],
) -> None:
    """The end effector while the target jumps (x, y, z over time, each goal dashed) and
    its speed profile, the jumps marked."""
    plt = _pyplot()
    fig, (pos, speed) = plt.subplots(2, 1, figsize=(7, 5.2), sharex=True)
    colours = ["tab:red", "tab:green", "tab:blue"]
    for k, axis in enumerate("xyz"):
        pos.plot(rep.t, rep.x[:, k], color=colours[k], label=axis)
        steps = np.array([goals[np.searchsorted(onsets, t, side="right") - 1][k] for t in rep.t])
        pos.plot(rep.t, steps, "--", color=colours[k], lw=0.9)
    speed.plot(rep.t, _speed(rep.t, rep.x), color="k")
    for ax in (pos, speed):
        for i, onset in enumerate(onsets[1:], start=2):
            ax.axvline(onset, color="grey", lw=0.8, ls=":")
            if ax is pos:
                ax.text(onset, ax.get_ylim()[1], f" {i}", va="top", fontsize=8)
    pos.set_ylabel("end effector (m); goal dashed")
    pos.legend(fontsize=8, loc="right")
    pos.set_title(f"{task}: the target jumps through positions 1-4", fontsize=9)
    speed.set_ylabel("speed (m/s)")
    speed.set_xlabel("time (s)")
    fig.tight_layout()
    _save(fig, path)


def perturbations_figure(path: Path, task: str, runs: dict, goal: np.ndarray) -> None:
    """The unperturbed, pushed and slowed runs from one start: paths and speed profiles."""
    plt = _pyplot()
    fig = plt.figure(figsize=(10, 4.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    speed = fig.add_subplot(1, 2, 2)
    styles = {"unperturbed": "k", "push": "tab:red", "slowed 0.5x": "tab:blue"}
    styles["slowed 0.25x"] = "tab:cyan"
    for name, rep in runs.items():
        ax.plot(*rep.x.T, color=styles.get(name, "grey"), label=name)
        speed.plot(rep.t, _speed(rep.t, rep.x), color=styles.get(name, "grey"), label=name)
    ax.scatter(*goal, color="k", marker="*", s=80)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(fontsize=8)
    ax.set_title(f"{task}: push mid-motion, velocity limits at 0.5x and 0.25x", fontsize=9)
    speed.set_xlabel("time (s)")
    speed.set_ylabel("speed (m/s)")
    speed.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)
