"""Where the package finds its own files, and where it writes by default.

The paper tables (``paper_tables.yaml``), the engines' scene scripts (every top-level
``*_scripts/`` folder: ``yade_scripts/``, ``lammps_scripts/``) and the studies' notes, the prose
of their report sections (``docs/studies/``), live at the top of the source checkout (DESIGN.md,
Layout).  A wheel ships copies of them as package data in
``replication/_shipped/`` (``setup.py`` puts them there), read through
:mod:`importlib.resources`; run from a checkout (``PYTHONPATH=.`` or ``pip install -e .``), the
top-level originals are used.  Either way the lookup is one call: :func:`tables_path`,
:func:`scripts_dir`, :func:`shipped_file`.

Generated files never go into the installation: datasets default to ``data/`` of the working
directory (:func:`default_data_dir`, or ``$REPLICATION_DATA_DIR``), figures to ``figures/``
(:func:`default_fig_dir`, or ``$REPLICATION_FIG_DIR``); the command line's ``--data-dir`` and
``--fig-dir`` override both.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

#: The folder of the package that holds the shipped copies (in a wheel only).
SHIPPED = "_shipped"
#: The paper tables' file name, at the top of the checkout and in the shipped folder.
TABLES = "paper_tables.yaml"
#: Environment variables that move the default output folders.
DATA_DIR_ENV = "REPLICATION_DATA_DIR"
FIG_DIR_ENV = "REPLICATION_FIG_DIR"

_CHECKOUT = Path(__file__).resolve().parent.parent


class ResourceMissing(FileNotFoundError):
    """A shipped file or folder is neither installed nor in a checkout; the message says which."""


def checkout() -> Path | None:
    """The source checkout this package runs from, or ``None`` for an installed wheel."""
    return _CHECKOUT if (_CHECKOUT / "pyproject.toml").is_file() else None


def _find(name: str, want_dir: bool) -> Path:
    shipped = resources.files(__package__).joinpath(SHIPPED, name)
    candidates = [shipped] if isinstance(shipped, Path) else []
    if checkout() is not None:
        candidates.append(_CHECKOUT / name)
    for path in candidates:
        if (path.is_dir() if want_dir else path.is_file()):
            return path
    where = " or ".join(str(p) for p in candidates) or f"the package's {SHIPPED}/ folder"
    raise ResourceMissing(f"{name}: not found in {where}; reinstall the package "
                          "(pip install granular-scaling-replication) or run from its checkout")


def tables_path() -> Path:
    """The shipped ``paper_tables.yaml`` (the checkout's, when running from one)."""
    return _find(TABLES, want_dir=False)


def scripts_dir(name: str) -> Path:
    """The folder of one engine's scene scripts, e.g. ``scripts_dir("yade_scripts")``.

    Parameters
    ----------
    name : str
        A top-level ``*_scripts`` folder of the checkout: ``"yade_scripts"`` or
        ``"lammps_scripts"``.

    Returns
    -------
    pathlib.Path
        A real folder (engines are given its files' paths).

    Raises
    ------
    ResourceMissing
        The folder is neither shipped with the installed package nor in the checkout.
    """
    if not name.endswith("_scripts") or "/" in name:
        raise ValueError(f"name: {name!r} is not a scripts folder like 'yade_scripts'")
    return _find(name, want_dir=True)


def shipped_file(relative: str) -> Path:
    """One shipped file other than the tables, by its path from the top of the checkout, e.g.
    ``shipped_file("docs/studies/seeds.md")`` (the studies' notes: ``setup.py``, ``SHIPPED``).

    Raises
    ------
    ResourceMissing
        The file is neither shipped with the installed package nor in the checkout.
    """
    return _find(relative, want_dir=False)


def _from_env(variable: str, default: str) -> Path:
    value = os.environ.get(variable, "").strip()
    return Path(value) if value else Path.cwd() / default


def default_data_dir() -> Path:
    """``$REPLICATION_DATA_DIR``, else ``data/`` of the working directory (never the install)."""
    return _from_env(DATA_DIR_ENV, "data")


def default_fig_dir() -> Path:
    """``$REPLICATION_FIG_DIR``, else ``figures/`` of the working directory."""
    return _from_env(FIG_DIR_ENV, "figures")
