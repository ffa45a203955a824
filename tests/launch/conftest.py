from __future__ import annotations

from tests.bus.conftest import procs  # noqa: F401 - the fixture: processes ended by pid
