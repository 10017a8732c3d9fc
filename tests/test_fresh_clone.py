"""A fresh clone computes nothing: ``figure all --tier quick`` reuses the committed datasets.

The tracked files of this checkout (as they are in the working tree, so the code under test
is the code checked) are copied into a temporary folder and committed there, as a clone would
hold them: the committed datasets, no run cache.  ``python -m replication figure all --tier
quick`` runs in that copy with the copy's package first on ``PYTHONPATH``, its home and caches
in the temporary folder, and every engine replaced by a stub that records that it was started
and fails.  It must exit 0 without starting an engine, create no run cache, and leave every
file byte for byte as it was, with nothing added: the figures and ``figures/REPORT.md`` it
redraws come out identical to the committed ones.  Measured: about 45 s (30 s of it the
command itself, the rest matplotlib building its font cache in the empty home; the copy 1 s).
"""
import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

STUB = """#!/bin/sh
echo "$0 $*" >> "{marker}"
exit 1
"""


def _tracked(repo: Path) -> list[str]:
    out = subprocess.run(["git", "ls-files", "-z"], cwd=repo, capture_output=True, check=True)
    return [name for name in out.stdout.decode().split("\0") if name]


def _snapshot(root: Path) -> dict[str, str]:
    """sha256 of every file under ``root`` (``.git`` aside), by its path."""
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*"))
            if p.is_file() and ".git" not in p.relative_to(root).parts}


@pytest.fixture
def fresh_clone(tmp_path):
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("needs git and a checkout")
    copy = tmp_path / "clone"
    for name in _tracked(REPO):
        src = REPO / name
        if src.is_file():  # a file deleted but not yet committed is not copied
            (copy / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, copy / name)
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    subprocess.run(["git", "init", "-q"], cwd=copy, check=True)
    subprocess.run(["git", "add", "-A"], cwd=copy, check=True)
    subprocess.run([*git, "commit", "-q", "-m", "clone"], cwd=copy, check=True)
    return copy


def test_figure_all_on_a_fresh_clone_computes_nothing(fresh_clone, tmp_path):
    marker = tmp_path / "engine_started"
    stubs = tmp_path / "stubs"
    stubs.mkdir()
    for name in ("yade", "mpirun", "lammps_python"):
        (stubs / name).write_text(STUB.format(marker=marker))
        (stubs / name).chmod(0o755)
    home = tmp_path / "home"
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("REPLICATION_") and k not in ("PYTHONPATH", "LAMMPS_PYTHON")}
    env.update(PATH=f"{stubs}{os.pathsep}{env.get('PATH', '')}", PYTHONPATH=str(fresh_clone),
               LAMMPS_PYTHON=str(stubs / "lammps_python"), HOME=str(home),
               XDG_CACHE_HOME=str(home / ".cache"), MPLCONFIGDIR=str(home / "matplotlib"),
               PYTHONDONTWRITEBYTECODE="1", MPLBACKEND="Agg")
    before = _snapshot(fresh_clone)
    res = subprocess.run([sys.executable, "-m", "replication", "figure", "all", "--tier", "quick"],
                         cwd=fresh_clone, env=env, capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    assert not marker.exists(), f"an engine was started: {marker.read_text()}"
    assert not (fresh_clone / "data" / "cache").exists(), "a run cache was created"
    after = _snapshot(fresh_clone)
    added = sorted(set(after) - set(before))
    changed = sorted(k for k in before if after.get(k) != before[k])
    assert not added and not changed, {"added": added, "changed or removed": changed}
    status = subprocess.run(["git", "status", "--porcelain", "--ignored"], cwd=fresh_clone,
                            capture_output=True, text=True, check=True).stdout
    assert status == "", status
