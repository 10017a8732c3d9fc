"""What every LAMMPS scene of this package shares: the frame, the contact law, beds and logging.

Runs in Debian's Python with the ``lammps`` module (Debian ``python3-lammps``), numpy and the
standard library; under ``mpirun -np N`` every rank runs the same script and only rank 0
writes files or progress lines.

Frame: the package's x-z plane (x forward, z up) is LAMMPS's x-y plane (``dimension 2``), so a
package z is a LAMMPS y, and a rotation +omega about the package's +y is -omega about LAMMPS's
+z (right-handed: x_L x y_L = z_L = -y_package).  Everything read or written by these scripts
(bed files, results) is in the package's frame; only the LAMMPS commands use LAMMPS's.

Contact law: ``pair_style gran/hooke/history k_n k_t gamma_n gamma_t mu 0`` (the paper's
engine and law, ``../shared/reference/dem.md``) with the coefficients the host sends, already
scaled by its stiffness knob (``law``: ``replication.dem.specs.ContactSpec.law``); the same law
on the walls (``fix wall/gran``).  Grains carry sphere masses rho 4/3 pi r^3 (set
explicitly, so the 2D density convention of the LAMMPS release does not matter).
"""
import json
import math
import os

import numpy as np
from lammps import lammps

#: Atom types: grains, the bar's spheres.
GRAIN, BAR = 1, 2
#: Neighbour skin [in units of r_min]: contacts move far less than this between rebuilds.
SKIN_R_MIN = 0.3


class Rank:
    """This process's MPI rank, and a broadcast of rank 0's values (one rank: no MPI)."""

    def __init__(self, lmp):
        self.rank = lmp.extract_setting("world_rank")
        self.size = lmp.extract_setting("world_size")
        self._comm = None
        if self.size > 1:
            from mpi4py import MPI

            self._comm = MPI.COMM_WORLD

    @property
    def root(self):
        return self.rank == 0

    def bcast(self, value):
        """Rank 0's ``value`` on every rank (wall-clock decisions must agree across ranks)."""
        return value if self._comm is None else self._comm.bcast(value, root=0)


def log(rank, obj):
    """One JSON line on stdout from rank 0, flushed (the host reads it as progress)."""
    if rank.root:
        print(json.dumps(obj), flush=True)


def save_atomic(rank, path, writer):
    """Rank 0 writes ``path`` through ``writer(tmp)`` to a temporary name, then renames it."""
    if rank.root:
        tmp = path + ".tmp" + os.path.splitext(path)[1]
        writer(tmp)
        os.replace(tmp, path)


def law_terms(law):
    """``k_n k_t gamma_n 0.0 mu 0`` of ``gran/hooke/history`` from the host's ``law`` (k_n,
    k_t [N/m], gamma_n [1/s], mu [-]); gamma_t = 0 and dampflag 0: no tangential dashpot."""
    return f"{law['k_n']} {law['k_t']} {law['gamma_n']} 0.0 {law['mu']} 0"


def grain_mass(r, density):
    """Sphere mass [kg] of a grain of radius ``r`` [m]."""
    return density * 4.0 / 3.0 * math.pi * np.asarray(r) ** 3


def new_lammps(box, r_max, r_min, dt, log_file="lammps.log", restart=None):
    """A LAMMPS instance with the 2D granular set-up: an empty box, or a restart file's state.

    ``box`` is (xlo, xhi, zlo, zhi) [m] in the package's frame (LAMMPS's y is its z), ignored
    with ``restart``.  LAMMPS writes its own log, errors included, to ``log_file`` (this build
    stops the process on an error instead of raising, so the host reads the reason there).
    """
    screen = [] if os.environ.get("LAMMPS_SCREEN") else ["-screen", "none"]
    lmp = lammps(cmdargs=[*screen, "-log", log_file, "-nocite"])
    if lmp.extract_setting("world_size") > 1:
        lmp.command("processors * 1 1")  # slabs along x: the bed is long and shallow
    if restart is not None:
        lmp.command(f"read_restart {restart}")
    else:
        xlo, xhi, zlo, zhi = box
        half = 2.0 * r_max
        for cmd in ("units si", "dimension 2", "atom_style sphere", "atom_modify map array",
                    "boundary f f p", f"region box block {xlo} {xhi} {zlo} {zhi} {-half} {half}",
                    "create_box 2 box"):
            lmp.command(cmd)
    for cmd in ("comm_modify vel yes",
                f"neighbor {SKIN_R_MIN * r_min} bin", "neigh_modify delay 0 every 1 check yes",
                "neigh_modify exclude type 2 2", f"timestep {dt}",
                "thermo_style custom step atoms", "thermo_modify lost ignore",
                "compute_modify thermo_temp extra/dof 0 dynamic/dof yes",
                "group grains type 1", "group bar type 2"):
        lmp.command(cmd)
    return lmp


def set_law(lmp, law):
    """The pair style of the host's ``law`` (:func:`law_terms`)."""
    lmp.command(f"pair_style gran/hooke/history {law_terms(law)}")
    lmp.command("pair_coeff * *")


def unfix(lmp, *fixes):
    """Delete the fixes of these ids that exist (this build stops on an unknown id)."""
    for fix in fixes:
        if lmp.has_id("fix", fix):
            lmp.command(f"unfix {fix}")


def set_walls(lmp, law, rear, front, floor):
    """Frictional walls with the grains' ``law``: x = rear, front and the floor z = floor [m]."""
    terms = f"hooke/history {law_terms(law)}"
    unfix(lmp, "side_walls", "floor_wall")
    lmp.command(f"fix side_walls grains wall/gran {terms} xplane {rear} {front}")
    lmp.command(f"fix floor_wall grains wall/gran {terms} yplane {floor} NULL")


def write_data(path, x, z, r, density, vx=None, vz=None, spin=None, atom_type=GRAIN):
    """A LAMMPS data file body (Atoms, Velocities) for grains at package (x, z), radii r [m].

    ``density`` [kg/m^3] gives sphere masses (see :func:`check_masses`); ``spin`` is the
    angular velocity about the package's +y [rad/s] (-omega_z in LAMMPS).
    Its box lines are the atoms' own bounds, inside the box they are added to (``read_data
    ... add append`` takes the union of the two boxes).
    """
    n = len(x)
    vx = np.zeros(n) if vx is None else vx
    vz = np.zeros(n) if vz is None else vz
    spin = np.zeros(n) if spin is None else spin
    ids = np.arange(1, n + 1)  # ``add append`` offsets them past the atoms already there
    rm = float(np.max(r))
    with open(path, "w") as fh:
        fh.write(f"LAMMPS data file\n\n{n} atoms\n2 atom types\n\n"
                 f"{np.min(x) - rm:.17g} {np.max(x) + rm:.17g} xlo xhi\n"
                 f"{np.min(z) - rm:.17g} {np.max(z) + rm:.17g} ylo yhi\n"
                 f"{-rm:.17g} {rm:.17g} zlo zhi\n\nAtoms # sphere\n\n")
        for i, xi, zi, ri in zip(ids, x, z, r, strict=True):
            fh.write(f"{i} {atom_type} {2 * ri:.17g} {density:.17g} {xi:.17g} {zi:.17g} 0\n")
        fh.write("\nVelocities\n\n")
        for i, a, b, w in zip(ids, vx, vz, spin, strict=True):
            fh.write(f"{i} {a:.17g} {b:.17g} 0 0 0 {-w:.17g}\n")


def add_atoms(lmp, path, group, dx=0.0):
    """Append the atoms of data file ``path`` shifted by ``dx`` [m] into ``group``."""
    lmp.command(f"read_data {path} add append shift {dx} 0 0 group {group}")


def check_masses(lmp, group, expected):
    """Stop unless the atoms of ``group`` weigh ``expected`` [kg] in all (to 1e-9).

    Data files carry the grain density, which this LAMMPS release turns into sphere masses
    rho 4/3 pi r^3 even in 2D; a release that uses disc areas instead would fail here.
    """
    lmp.command(f"variable check_mass equal mass({group})")
    got = lmp.extract_variable("check_mass")
    if not abs(got - expected) <= 1e-9 * expected:
        raise RuntimeError(f"{group}: LAMMPS gives a mass of {got:.9g} kg, expected "
                           f"{expected:.9g} kg (sphere masses); this release converts "
                           "densities otherwise")


def grain_arrays(lmp):
    """Package-frame arrays of every grain: (ids, x, z, r, vx, vz, spin) gathered on all ranks.

    ``gather_atoms_concat`` takes every rank's atoms in one order whatever their ids (deleted
    grains leave gaps), so the arrays of one call line up, and every rank gets the same ones.
    """
    n = int(lmp.get_natoms())

    def get(name, dtype, count):
        return np.array(lmp.gather_atoms_concat(name, dtype, count)[: n * count]).reshape(n, -1)

    ids = get("id", 0, 1)[:, 0].astype(np.int64)
    types = get("type", 0, 1)[:, 0].astype(np.int64)
    pos, vel, om = get("x", 1, 3), get("v", 1, 3), get("omega", 1, 3)
    rad = get("radius", 1, 1)[:, 0]
    g = types == GRAIN
    return (ids[g], pos[g, 0], pos[g, 1], rad[g], vel[g, 0], vel[g, 1], -om[g, 2])


def read_bed(path):
    """An engine-neutral bed file (``bed.npz``): a dict of arrays and its ``meta`` dict."""
    with np.load(path, allow_pickle=False) as d:
        out = {k: d[k] for k in d.files if k != "meta_json"}
        out["meta"] = json.loads(str(d["meta_json"]))
    return out


def write_bed(rank, path, x, z, r, vx, vz, spin, meta):
    """The engine-neutral bed file: grain centres x, z [m], radii r [m], velocities [m/s],
    spins about +y [rad/s] in the package's frame, and ``meta`` (walls, g, law, settling)."""
    def writer(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, x=x, z=z, r=r, vx=vx, vz=vz, spin=spin,
                     meta_json=np.array(json.dumps(meta)))
    save_atomic(rank, path, writer)
