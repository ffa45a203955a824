from __future__ import annotations

from pathlib import Path

import pytest

from shared.bus.keys import Keys
from shared.bus.mcap_log import LogWriter
from shared.bus.messages import Header, JointState
from shared.ds import FitOptions, fit, load_demos
from shared.ds.model import StableDS

REPO = Path(__file__).resolve().parents[2]
PINGPONG = REPO / "examples" / "pingpong_3d.csv"


def record_joint_states(
    path: Path, robot: str, names: list[str], positions: list[list[float]], period_ns: int
) -> Path:
    """A real MCAP recording of `robot`'s joint states, one every `period_ns` from t = 1 s."""
    keys = Keys()
    with LogWriter(path) as writer:
        for i, q in enumerate(positions):
            t = 1_000_000_000 + i * period_ns
            state = JointState(header=Header(stamp_ns=t), names=names, position=q)
            writer.write(
                keys.joint_state(robot),
                state.model_dump_json().encode(),
                log_time_ns=t,
                publish_time_ns=t,
                message_type=JointState,
            )
    return path


@pytest.fixture(scope="session")
def pingpong_model(tmp_path_factory: pytest.TempPathFactory) -> tuple[StableDS, Path]:
    """A real 3-D model (the bundled ping-pong strokes), fitted once, and its file."""
    model = fit(load_demos(PINGPONG), FitOptions(random_state=0, k_max=5))
    path = tmp_path_factory.mktemp("model") / "pingpong.json"
    model.save(path)
    return model, path


# The bus fixtures (hub, test session, processes cleaned up by pid) are the bus tests' own.
from tests.bus.conftest import bus, endpoint, env, hub, procs  # noqa: E402, F401
