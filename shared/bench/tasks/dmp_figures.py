"""The DMP comparison's figures (bench/tasks_dmp.py): ours and the DMP in the same loop."""

from __future__ import annotations

from pathlib import Path

from shared.bench.tasks.figures import _pyplot, _save

COLOURS = {"ours": "tab:red", "dmp": "tab:blue"}


def _views(plt, ctx, title: str):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, (i, j) in zip(axes, ((0, 1), (1, 2)), strict=True):
        for k in range(len(ctx.demos)):
            demo = ctx.demo_world(k)
            label = "demonstrations" if k == 0 else None
            ax.plot(demo[:, i], demo[:, j], color="0.65", lw=2.2, alpha=0.7, label=label)
        ax.set_xlabel(f"{'xyz'[i]} (m)")
        ax.set_ylabel(f"{'xyz'[j]} (m)")
        ax.set_aspect("equal", adjustable="datalim")
    fig.suptitle(title, fontsize=10)
    return fig, axes


def shifts_figure(path: Path, ctx, runs: dict, title: str) -> None:
    """Ours and the DMP while the target jumps (top and side views), each goal numbered;
    the demonstrations (grey) show the side the hand should come from. `runs`: label ->
    ShiftRun, the label starting with the method's name."""
    plt = _pyplot()
    fig, axes = _views(plt, ctx, title)
    for n, (name, played) in enumerate(runs.items()):
        x = played.rep.x
        colour = COLOURS[name.split()[0]]
        style = "-" if n % 4 < 2 else "--"
        for ax, (i, j) in zip(axes, ((0, 1), (1, 2)), strict=True):
            ax.plot(x[:, i], x[:, j], style, color=colour, lw=1.2, label=name)
            for k, goal in enumerate(played.goals, start=1):
                ax.scatter(goal[i], goal[j], marker="*", color=colour, s=70, zorder=5)
                if name.startswith("ours"):
                    ax.annotate(str(k), (goal[i], goal[j]), fontsize=8, xytext=(3, 3),
                                textcoords="offset points")  # fmt: skip
    axes[0].legend(fontsize=8, loc="best")
    fig.tight_layout()
    _save(fig, path)


def generalisation_figure(path: Path, ctx, paths: dict) -> None:
    """Every grid start's path, ours and the DMP's, beside the demonstrations."""
    plt = _pyplot()
    fig, axes = _views(plt, ctx, f"{ctx.task}: from a grid of starts, ours (red) and DMP (blue)")
    for name, runs in paths.items():
        for n, rep in enumerate(runs):
            for ax, (i, j) in zip(axes, ((0, 1), (1, 2)), strict=True):
                ax.plot(rep.x[:, i], rep.x[:, j], color=COLOURS[name], lw=0.9, alpha=0.8,
                        label=name if n == 0 else None)  # fmt: skip
                ax.plot(rep.x[0, i], rep.x[0, j], "k.", ms=3)
    axes[0].legend(fontsize=8, loc="best")
    fig.tight_layout()
    _save(fig, path)
