"""Figures of `attractor bench systems`, after the paper's Figs. 6-11 and 13-15 (matplotlib Agg).

- `{system}.png` (Figs. 6-10): true flow and demonstrations; the GMM over the training data;
  learned flow with test rollouts (learned solid, true dashed); speed profiles.
- `confidence.png` (Fig. 11): the likelihood map of each 2-D model with its -10 contour.
- `region_system4.png` (Fig. 13): the region C verified by the core, with the data box.
- `noisy_system4.png` (Fig. 14): noisy training data, learned over noisy, learned over true.
- `system5_two_attractors.png` (Fig. 15): System 5 learned around both stable equilibria.

Drawing only: every fit and score comes from bench/systems.py (see systems_results.py).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from shared.bench.provenance import log, save_png  # noqa: E402
from shared.bench.systems.results import SystemRun, TwoAttractors  # noqa: E402
from shared.ds.plot import draw_ellipses  # noqa: E402

DPI = 70


def _grid(system, pad: float = 0.15, n: int = 60):
    lo = system.region_lo - pad * system.extent
    hi = system.region_hi + pad * system.extent
    xs, ys = np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n)
    XX, YY = np.meshgrid(xs, ys)
    return xs, ys, XX, YY, np.column_stack([XX.ravel(), YY.ravel()])


def _box(ax, lo, hi, **kw):
    ax.add_patch(Rectangle(lo[:2], hi[0] - lo[0], hi[1] - lo[1], fill=False, **kw))


def _ellipses(ax, model, dims=(0, 1)):
    draw_ellipses(ax, model, *dims, alpha=0.35, linewidth=0.8)


def _stream(ax, f, system, color, density=1.0, lw=0.7):
    xs, ys, XX, YY, P = _grid(system)
    with np.errstate(all="ignore"):
        V = f(P)
    U, W = V[:, 0].reshape(XX.shape), V[:, 1].reshape(XX.shape)
    ax.streamplot(xs, ys, U, W, color=color, density=density, linewidth=lw, arrowsize=0.7)


def _finish(fig, path: Path, written: list[str]) -> None:
    fig.tight_layout()
    save_png(fig, path, DPI, colors=256)  # a third of the size, same look for line art
    written.append(str(path))
    log(f"  wrote {path} ({path.stat().st_size // 1024} kB)")


def system_figure(run: SystemRun, path: Path, written: list[str]) -> None:
    system, fit = run.system, run.clean
    if fit.model is None:
        return
    model, pairs, demos = fit.model, fit.pairs, fit.demos
    title = f"{system.name}: K={model.n_components}"
    if system.dim == 2:
        fig, axes = plt.subplots(2, 2, figsize=(10, 8))
        a, b, c, d = axes.ravel()
        _stream(a, system.f, system, "0.5")
        for demo in demos:
            a.plot(demo.x[:, 0], demo.x[:, 1], "r", lw=1.5)
        a.set_title("(a) true flow, demonstrations (red)")
        X = np.concatenate([demo.x for demo in demos])
        b.plot(X[:, 0], X[:, 1], ".", ms=1, color="tab:red")
        _ellipses(b, model)
        b.set_title("(b) GMM (2 sd, position marginals) on the data")
        _stream(c, system.f, system, "0.8", lw=0.5)
        _stream(c, model.velocity, system, "tab:blue", density=0.8)
        for _t, Xt, _, P, _ in pairs:
            c.plot(Xt[:, 0], Xt[:, 1], "k--", lw=1)
            c.plot(P[:, 0], P[:, 1], "tab:green", lw=1.2)
        c.set_title("(c) learned flow (blue); tests: learned (green), true (dashed)")
        for ax in (a, b, c):
            _box(ax, system.region_lo, system.region_hi, ec="k", lw=1)
            ax.plot(*system.target[:2], "k*", ms=10)
            lo = system.region_lo - 0.15 * system.extent
            hi = system.region_hi + 0.15 * system.extent
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_xlabel("x1")
            ax.set_ylabel("x2")
    else:
        fig = plt.figure(figsize=(12, 8))
        a = fig.add_subplot(2, 2, 1, projection="3d")
        for demo in demos:
            a.plot(*demo.x.T, "r", lw=1.2)
        for _t, Xt, _, P, _ in pairs:
            a.plot(*Xt.T, "k--", lw=0.8)
            a.plot(*P.T, "tab:green", lw=1)
        a.scatter(*system.target, c="k", marker="*", s=80)
        a.set_title("(a) demonstrations (red); tests: learned (green), true (dashed)", fontsize=9)
        for k, (i, j) in enumerate(((0, 1), (0, 2))):
            ax = fig.add_subplot(2, 2, 2 + k)
            X = np.concatenate([demo.x for demo in demos])
            ax.plot(X[:, i], X[:, j], ".", ms=1, color="tab:red")
            _ellipses(ax, model, (i, j))
            for _, Xt, _, P, _ in pairs[:8]:
                ax.plot(Xt[:, i], Xt[:, j], "k--", lw=0.8)
                ax.plot(P[:, i], P[:, j], "tab:green", lw=1)
            ax.set_xlabel(f"x{i + 1}")
            ax.set_ylabel(f"x{j + 1}")
            ax.set_title(f"({'bc'[k]}) GMM and tests, x{i + 1}-x{j + 1}")
        d = fig.add_subplot(2, 2, 4)
    for t, _, V, _, Vl in pairs:
        d.plot(t, np.linalg.norm(V, axis=1), "k--", lw=0.8)
        d.plot(t, np.linalg.norm(Vl, axis=1), "tab:green", lw=1)
    d.set_xlabel("t [s]")
    d.set_ylabel("|velocity|")
    d.set_title("(d) speed profiles: learned (green), true (dashed)")
    fig.suptitle(title)
    _finish(fig, path, written)


def confidence_figure(
    runs: list[SystemRun], path: Path, written: list[str], threshold: float = -10.0
):
    two_d = [r for r in runs if r.system.dim == 2 and r.clean.model is not None]
    if not two_d:
        return
    fig, axes = plt.subplots(1, len(two_d), figsize=(4.2 * len(two_d), 3.8), squeeze=False)
    for ax, run in zip(axes[0], two_d, strict=True):
        system, model = run.system, run.clean.model
        lo, hi = system.region_lo - 0.6 * system.extent, system.region_hi + 0.6 * system.extent
        xs, ys = np.linspace(lo[0], hi[0], 120), np.linspace(lo[1], hi[1], 120)
        XX, YY = np.meshgrid(xs, ys)
        L = model.likelihood(np.column_stack([XX.ravel(), YY.ravel()])).reshape(XX.shape)
        im = ax.pcolormesh(XX, YY, np.maximum(L, -40), cmap="jet", shading="auto")
        ax.contour(XX, YY, L, levels=[threshold], colors="w", linewidths=1.5, linestyles="solid")
        for demo in run.clean.demos:
            ax.plot(demo.x[:, 0], demo.x[:, 1], "k", lw=1)
        _box(ax, system.region_lo, system.region_hi, ec="w", lw=1, ls="--")
        ax.set_title(f"{system.name}: log max density (white: {threshold:g})", fontsize=9)
        fig.colorbar(im, ax=ax, fraction=0.046)
    _finish(fig, path, written)


def region_figure(run: SystemRun, path: Path, written: list[str]) -> None:
    fit = run.clean
    if fit.model is None or not fit.summary.get("core_region"):
        return
    system, model, region = run.system, fit.model, fit.summary["core_region"]
    lo, hi = np.array(region["initial_lower"]), np.array(region["initial_upper"])
    view = type("V", (), {"region_lo": lo, "region_hi": hi, "extent": hi - lo})
    fig, ax = plt.subplots(figsize=(7, 5.5))
    _stream(ax, model.velocity, view, "tab:blue", density=1.1)
    for demo in fit.demos:
        ax.plot(demo.x[:, 0], demo.x[:, 1], "r", lw=1.5)
    _box(ax, region["initial_lower"], region["initial_upper"], ec="0.5", ls=":", lw=1.5)
    _box(ax, region["data_lower"], region["data_upper"], ec="k", ls="--", lw=1)
    _box(ax, region["lower"], region["upper"], ec="red", lw=2.5)
    ax.plot(*system.target, "o", mfc="none", mec="k", ms=14, mew=2)
    for point in region["spurious_attractors"]:
        ax.plot(*point[:2], "o", mfc="none", mec="m", ms=14, mew=2)
    ax.set_xlim(lo[0] - 0.15 * (hi - lo)[0], hi[0] + 0.15 * (hi - lo)[0])
    ax.set_ylim(lo[1] - 0.15 * (hi - lo)[1], hi[1] + 0.15 * (hi - lo)[1])
    ax.set_title(
        f"{system.name}: verified C (red, {region['volume_ratio']:.2f}x the data box, dashed),"
        f"\ninitial guess dotted, {region['converged_fraction']:.0%} of {region['n_starts']}"
        " starts converge,"
        f" {len(region['spurious_attractors'])} spurious attractors",
        fontsize=9,
    )
    _finish(fig, path, written)


def noisy_figure(run: SystemRun, path: Path, written: list[str]) -> None:
    if run.noisy is None or run.noisy.model is None:
        return
    system, model, demos = run.system, run.noisy.model, run.noisy.demos
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    starts = np.array([demo.x[0] for demo in demos])
    steps = int(round(system.duration / system.dt))
    learned = model.rollout(starts, system.dt, steps)
    true = system.integrate(starts, steps=steps)[0]
    for demo in demos:
        for ax in axes[:2]:
            ax.plot(demo.x[:, 0], demo.x[:, 1], color="tab:red", lw=0.8, alpha=0.8)
    for j in range(len(starts)):
        axes[1].plot(learned[:, j, 0], learned[:, j, 1], "tab:green", lw=1.5)
        axes[2].plot(true[j, :, 0], true[j, :, 1], "k--", lw=1)
        axes[2].plot(learned[:, j, 0], learned[:, j, 1], "tab:green", lw=1.5)
    titles = (
        f"(a) training data, sigma^2={run.entry['noisy']['sigma2']}",
        "(b) learned (green) over the noisy data",
        "(c) learned (green) vs true (dashed)",
    )
    for ax, title in zip(axes, titles, strict=True):
        _box(ax, system.region_lo, system.region_hi, ec="k", lw=0.8)
        ax.set_title(title, fontsize=10)
        ax.plot(*system.target, "k*", ms=9)
    fig.suptitle(f"{system.name} from noisy demonstrations: K={model.n_components}")
    _finish(fig, path, written)


def two_attractor_figure(result: TwoAttractors, path: Path, written: list[str]) -> None:
    """Fig. 15: the demonstrations near both stable equilibria of System 5, one model."""
    if result.model is None:
        return
    model, demos = result.model, result.demos
    fig = plt.figure(figsize=(11, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    bx = fig.add_subplot(1, 2, 2)
    colors = ("tab:blue", "tab:purple")
    n = len(demos) // 2
    for k, (system, color, (learned, true)) in enumerate(
        zip(result.systems, colors, result.tests, strict=True)
    ):
        for demo in demos[k * n : (k + 1) * n]:
            ax.plot(*demo.x.T, "r", lw=0.8)
            bx.plot(demo.x[:, 0], demo.x[:, 1], "r", lw=0.8)
        for j in range(learned.shape[1]):
            ax.plot(*true[j].T, "k--", lw=0.7)
            ax.plot(*learned[:, j].T, color=color, lw=1.2)
            bx.plot(true[j, :, 0], true[j, :, 1], "k--", lw=0.7)
            bx.plot(learned[:, j, 0], learned[:, j, 1], color=color, lw=1.2)
        ax.scatter(*system.target, c="k", marker="*", s=90)
        bx.plot(*system.target[:2], "k*", ms=11)
    ax.set_title("demonstrations (red), learned flows to B (blue) and A (purple)", fontsize=9)
    bx.set_xlabel("x1")
    bx.set_ylabel("x2")
    bx.set_title(f"x1-x2; K={model.n_components}, report passed={model.report.passed}", fontsize=9)
    fig.suptitle("System 5 with two attractors (Fig. 15)")
    _finish(fig, path, written)


def write_figures(
    runs: list[SystemRun], two_attractors: TwoAttractors | None, out_dir: Path
) -> list[str]:
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[str] = []
    for run in runs:
        system_figure(run, out_dir / f"{run.system.name}.png", written)
    confidence_figure(runs, out_dir / "confidence.png", written)
    for run in runs:
        if run.system.name == "system4":
            region_figure(run, out_dir / "region_system4.png", written)
            noisy_figure(run, out_dir / "noisy_system4.png", written)
    if two_attractors is not None:
        two_attractor_figure(two_attractors, out_dir / "system5_two_attractors.png", written)
    return written
