"""Pictures of a learned model: streamlines, GMM ellipses, demonstrations, region C, confidence.

2-D models get one panel of the field and one of the confidence map. Higher-dimensional
models are shown as projections on every pair of axes, the field sliced through the
attractor (the other coordinates held at the attractor's).
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import combinations
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Ellipse, Rectangle  # noqa: E402

from shared.ds.demos import Demonstration  # noqa: E402
from shared.ds.model import StableDS  # noqa: E402

GRID = 120


def plot_model(
    model: StableDS,
    path: str | Path,
    demos: Sequence[Demonstration] | None = None,
    title: str | None = None,
    format: str | None = None,
) -> Path:
    """Write the figure to `path` (PNG unless `format` or the suffix says otherwise) and
    return the path. ValueError when the field or a reproduction is not finite: such a
    picture would show a model that does not work as one that does."""
    pairs = list(combinations(range(model.dim), 2)) if model.dim > 1 else [(0, 0)]
    pairs = pairs[:3]
    if len(pairs) == 1:  # field and confidence side by side
        fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.8), squeeze=False)
        panels = [(axes[0, 0], axes[0, 1], *pairs[0])]
    else:  # one column per projection
        fig, axes = plt.subplots(2, len(pairs), figsize=(5.2 * len(pairs), 9.0), squeeze=False)
        panels = [(axes[0, c], axes[1, c], i, j) for c, (i, j) in enumerate(pairs)]
    try:
        lower, upper = _view(model, demos)
        for field_ax, confidence_ax, i, j in panels:
            _field_panel(field_ax, model, demos, lower, upper, i, j)
            _confidence_panel(confidence_ax, model, lower, upper, i, j)
        fig.suptitle(title or _default_title(model))
        fig.tight_layout()
        path = Path(path)
        fig.savefig(path, dpi=90, format=format)
    finally:
        plt.close(fig)
    return path


def _default_title(model: StableDS) -> str:
    report = model.report
    verdict = "passed every check" if report.passed else f"FAILED: {report.failure}"
    return f"K={model.n_components}, {verdict}"


def _view(model: StableDS, demos) -> tuple[np.ndarray, np.ndarray]:
    """The plotted box: the initial region C (or the data with a margin)."""
    regions = model.report.regions
    if regions:
        lower = np.min([r["initial_lower"] for r in regions], axis=0)
        upper = np.max([r["initial_upper"] for r in regions], axis=0)
        return lower, upper
    points = np.concatenate([d.x for d in demos]) if demos else model.means_[:, : model.dim]
    span = np.ptp(points, axis=0) + 1e-9
    return points.min(axis=0) - 0.5 * span, points.max(axis=0) + 0.5 * span


def _slice_grid(model, lower, upper, i, j):
    """A GRID x GRID mesh over axes i, j; other coordinates at the first attractor."""
    gi = np.linspace(lower[i], upper[i], GRID)
    gj = np.linspace(lower[j], upper[j], GRID)
    A, B = np.meshgrid(gi, gj)
    points = np.tile(model.attractors[0], (A.size, 1))
    points[:, i], points[:, j] = A.ravel(), B.ravel()
    return A, B, points


def draw_ellipses(
    ax, model: StableDS, i: int = 0, j: int = 1, color=lambda k: "tab:orange", **style
) -> None:
    """The learned components as 2-sd ellipses of their (x_i, x_j) marginals.

    The far-field (background) components are left out: they would cover the plot.
    `color(k)` gives the face colour of component k; `style` goes to the patches.
    """
    for k in range(model.n_components):
        cov = model.covariances_[k][np.ix_([i, j], [i, j])]
        values, vectors = np.linalg.eigh(cov)
        angle = np.degrees(np.arctan2(vectors[1, 1], vectors[0, 1]))
        width, height = 4.0 * np.sqrt(np.maximum(values[::-1], 0))
        ax.add_patch(
            Ellipse(
                model.means_[k, [i, j]],
                width,
                height,
                angle=angle,
                facecolor=color(k),
                edgecolor="k",
                **style,
            )
        )


def _field_panel(ax, model, demos, lower, upper, i, j) -> None:
    A, B, points = _slice_grid(model, lower, upper, i, j)
    V = _finite(model.velocity(points), f"the field on the x{i + 1}-x{j + 1} plane")
    speed = np.linalg.norm(V[:, [i, j]], axis=1).reshape(A.shape)
    ax.streamplot(
        A,
        B,
        V[:, i].reshape(A.shape),
        V[:, j].reshape(A.shape),
        color=np.log1p(speed / (np.median(speed) + 1e-300)),
        cmap="Blues",
        density=1.4,
        linewidth=0.7,
        arrowsize=0.7,
    )
    d = model.dim
    draw_ellipses(
        ax,
        model,
        i,
        j,
        lambda k: "tab:orange" if k in model.attractor_components_ else "tab:green",
        alpha=0.25,
        linewidth=0.5,
    )
    for region in model.report.regions:
        lo, hi = np.array(region["lower"]), np.array(region["upper"])
        colour = "tab:red" if region["passed"] else "tab:gray"
        ax.add_patch(
            Rectangle(
                (lo[i], lo[j]), hi[i] - lo[i], hi[j] - lo[j], fill=False, edgecolor=colour, lw=1.5
            )
        )
        for point in region["spurious_attractors"]:
            ax.plot(point[i], point[j], "x", color="tab:red", ms=9, mew=2)
    if demos:
        for demo in demos:
            ax.plot(demo.x[:, i], demo.x[:, j], color="tab:red", lw=1.2)
        duration = float(np.median([demo.t[-1] - demo.t[0] for demo in demos]))
        starts = np.array([demo.x[0] for demo in demos])
        paths = _finite(model.rollout(starts, dt=duration / 300, steps=600), "a reproduction")
        for n in range(len(demos)):
            ax.plot(paths[:, n, i], paths[:, n, j], "k--", lw=1.0)
    ax.plot(model.attractors[:, i], model.attractors[:, j], "k*", ms=12)
    ax.set_xlim(lower[i], upper[i])
    ax.set_ylim(lower[j], upper[j])
    ax.set_xlabel(f"x{i + 1}")
    ax.set_ylabel(f"x{j + 1}")
    ax.set_title("field (slice)" if d > 2 else "field, GMM, demos (red), reproductions (dashed)")


def _finite(values: np.ndarray, what: str) -> np.ndarray:
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{what} has NaN or infinite values: the model cannot be drawn")
    return values


def _confidence_panel(ax, model, lower, upper, i, j) -> None:
    A, B, points = _slice_grid(model, lower, upper, i, j)
    L = np.maximum(model.likelihood(points).reshape(A.shape), -60.0)
    mesh = ax.pcolormesh(A, B, L, cmap="inferno", shading="auto")
    threshold = model.options.confidence_threshold
    if L.min() < threshold < L.max():
        ax.contour(A, B, L, levels=[threshold], colors="w", linewidths=1.0)
    plt.colorbar(mesh, ax=ax, label="log max_k pi_k N_k(x)")
    ax.plot(model.attractors[:, i], model.attractors[:, j], "w*", ms=12)
    ax.set_xlabel(f"x{i + 1}")
    ax.set_ylabel(f"x{j + 1}")
    ax.set_title(f"confidence map (Eq. 18 variant; contour at {threshold:g})")
