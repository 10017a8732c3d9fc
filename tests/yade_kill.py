"""Kill a YADE scene with SIGKILL once it has written a whole checkpoint (for resume tests)."""
import os
import signal
import subprocess
import time

import pytest

from replication.dem.yade_env import find_yade


def kill_after_first_checkpoint(scene) -> int:
    """Start ``scene`` in its folder, SIGKILL its process group as soon as both checkpoint files
    exist, and return the exit code (``-SIGKILL``); fail the test if it ends first."""
    scene.prepare()
    folder = scene.folder
    with open(folder / "first_attempt.txt", "w") as out:
        proc = subprocess.Popen(scene.command(find_yade()), cwd=folder, stdout=out,
                                stderr=subprocess.STDOUT, start_new_session=True)
        try:
            while not ((folder / "checkpoint.npz").exists()
                       and (folder / "checkpoint.yade.gz").exists()):
                if proc.poll() is not None:
                    pytest.fail(f"the run ended (exit {proc.returncode}) before a checkpoint; "
                                "lengthen duration_t_tilde")
                time.sleep(0.2)
            os.killpg(proc.pid, signal.SIGKILL)
        finally:
            proc.wait()
    return proc.returncode
