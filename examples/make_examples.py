"""Regenerate the bundled example demonstrations (run once; the CSVs are committed).

.venv/bin/python examples/make_examples.py
"""

from pathlib import Path

from shared.ds import Demonstration, save_demos
from shared.eval.lasa import load_shape
from shared.eval.pingpong import pingpong_3d

HERE = Path(__file__).parent


def main() -> None:
    # LASA "Sshape", demonstrations 1-4, every 4th sample: a 2-D example that needs K > 2.
    sshape = [
        Demonstration(t=d.t[::4], x=d.x[::4], label=i + 1)
        for i, d in enumerate(load_shape("Sshape")[:4])
    ]
    save_demos(HERE / "sshape_2d.csv", sshape, velocities=False)
    # Six 3-D ping-pong forehand strokes ending at the ball, every 2nd sample.
    strokes = [Demonstration(t=d.t[::2], x=d.x[::2], label=d.label) for d in pingpong_3d(seed=1)]
    save_demos(HERE / "pingpong_3d.csv", strokes, velocities=False)


if __name__ == "__main__":
    main()
