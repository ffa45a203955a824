"""A process that ignores SIGTERM and starts a helper in a session of its own that does too.

`python -m tests.support.stubborn NAME [exit]`: the supervisor tests start it as if it were a
service; it prints the helper's pid, then waits (or, with `exit`, fails after a line).
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time

HELPER = "import signal, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); time.sleep(600)"

if __name__ == "__main__":
    if sys.argv[2:] == ["exit"]:
        print("something went wrong here", flush=True)
        sys.exit(3)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    helper = subprocess.Popen([sys.executable, "-c", HELPER], start_new_session=True)
    print(f"helper pid {helper.pid}", flush=True)
    time.sleep(600)
