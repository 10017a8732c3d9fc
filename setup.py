"""Build hook: a wheel ships the paper tables, the engines' scene scripts and the studies' notes
as package data.

The checkout keeps ``paper_tables.yaml``, every ``*_scripts/`` folder and ``docs/studies/`` (the
prose of the report's study sections) at its top level (DESIGN.md, Layout); ``build_py`` copies
them into ``replication/_shipped/`` of the build, where ``replication.resources`` finds them
through ``importlib.resources``.  Everything else is
declared in ``pyproject.toml``; ``MANIFEST.in`` puts the same files into the sdist.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
SHIPPED = ["paper_tables.yaml", *sorted(p.name for p in HERE.glob("*_scripts") if p.is_dir()),
           "docs/studies"]
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "*.tmp")


class BuildWithShipped(build_py):
    """``build_py``, then the shipped copies into ``replication/_shipped/``."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):  # an editable install reads the checkout's own files
            return
        target = Path(self.build_lib) / "replication" / "_shipped"
        for name in SHIPPED:
            source = HERE / name
            if source.is_dir():
                shutil.copytree(source, target / name, ignore=IGNORE, dirs_exist_ok=True)
            else:
                target.mkdir(parents=True, exist_ok=True)
                shutil.copy2(source, target / name)


setup(cmdclass={"build_py": BuildWithShipped})
