"""Figure modules draw on Figures of their own: importing them never switches the backend."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_importing_the_figure_modules_leaves_the_backend_alone():
    code = ("import matplotlib; matplotlib.use('svg')\n"
            "import importlib, pkgutil, replication.figures as f\n"
            "for m in pkgutil.iter_modules(f.__path__): importlib.import_module(f'{f.__name__}.{m.name}')\n"
            "import sys; assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'\n"
            "print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                         check=True, env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"})
    assert out.stdout.strip() == "svg"
