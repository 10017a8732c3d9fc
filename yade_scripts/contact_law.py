"""Contact law shared by every DEM scene: the paper's LAMMPS ``gran/hooke/history`` in YADE.

Runs inside YADE's interpreter (numpy, yade and the standard library only).

Mapping (chosen from the binary-collision check in ``collision.py``)
-------------------------------------------------------------------
LAMMPS ``pair_style gran/hooke/history`` (the paper's engine) uses, per contact,

    F_n = k_n delta - m_eff gamma_n v_n          (never clipped)
    F_t = -k_t xi_s   (gamma_t = 0),  |F_t| <= mu |F_n|

with m_eff = m_i m_j / (m_i + m_j) and, for a grain of a rigid body, the whole body's mass.
YADE's ``FrictViscoMat`` + ``Ip2_FrictViscoMat_FrictViscoMat_FrictViscoPhys`` +
``Law2_ScGeom_FrictViscoPhys_CundallStrackVisco`` has the same structure (constant k_n and
k_t = kRatio k_n, a linear normal dashpot whose force is not clipped, a Coulomb-capped
history spring and no tangential dashpot), but it computes the normal dashpot as
cn = 2 sqrt(m_eff k_n) beta, i.e. proportional to sqrt(m_eff) instead of m_eff.  The
``DampingFixer`` below therefore overwrites every new contact's ``cn`` with the exact
m_eff gamma_n once, in a PyRunner placed before the interaction loop, so the dashpot of each
contact is the LAMMPS one from its first force evaluation on.

Tangential damping: gamma_t = 0 (LAMMPS ``dampflag 0``), the classic choice of the granular
set-ups of the paper's lineage; the paper does not state gamma_t.

The law a scene uses (``law``: k_n, k_t, gamma_n, mu) comes from the host already scaled by
its stiffness knob (``replication.dem.specs.ContactSpec.law``); the scripts apply it as given.
"""
import math

import numpy as np
from yade import O
from yade.wrapper import (
    Bo1_Sphere_Aabb,
    Bo1_Wall_Aabb,
    ForceResetter,
    FrictViscoMat,
    Ig2_Sphere_Sphere_ScGeom,
    Ig2_Wall_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_FrictViscoMat_FrictViscoMat_FrictViscoPhys,
    Law2_ScGeom_FrictViscoPhys_CundallStrackVisco,
    MatchMaker,
    NewtonIntegrator,
    PyRunner,
)

#: Mass given to walls in the effective-mass table [kg]: large and finite, so that
#: m_eff(grain, wall) = m_grain to 1e-20 relative.
WALL_MASS = 1.0e20

#: Placeholder per-material normal damping ratio [-]; any nonzero value makes YADE create
#: the dashpot, whose coefficient is then overwritten by ``DampingFixer``.
PLACEHOLDER_BETA = 0.1


def law_of(spec, law=None):
    """The contact coefficients a scene uses: the host's ``law`` with the grains' density.

    Parameters
    ----------
    spec : dict
        A scene input: ``law`` (``k_n``, ``k_t`` [N/m], ``gamma_n`` [1/s], ``mu`` [-], already
        scaled by the host) and ``material`` (``density`` [kg/m^3], ``r_min``, ``r_max`` [m]).
    law : dict, optional
        Another law of the same form (a stiffening stage's), instead of ``spec["law"]``.

    Returns
    -------
    dict
        ``k_n``, ``k_t``, ``gamma_n``, ``mu`` and ``density``.
    """
    law = spec["law"] if law is None else law
    return {"k_n": float(law["k_n"]), "k_t": float(law["k_t"]),
            "gamma_n": float(law["gamma_n"]), "mu": float(law["mu"]),
            "density": float(spec["material"]["density"])}


def placeholder_beta(law, mass):
    """YADE damping ratio that makes its dashpot exact for two equal grains of ``mass`` [kg].

    YADE's Ip2 sets cn = 2 sqrt(m_eff k_n) (beta_1 + beta_2) / 2; for m_1 = m_2 = m,
    m_eff = m / 2 and the LAMMPS value m_eff gamma_n needs beta = gamma_n sqrt(m / 2) / (2 sqrt(k_n)).
    """
    return law["gamma_n"] * math.sqrt(0.5 * mass) / (2.0 * math.sqrt(law["k_n"]))


class Materials:
    """Grain size classes, each with its own YADE material, plus one wheel/wall material.

    All materials have the same density and friction; they differ only in the placeholder
    damping ratio (``placeholder_beta`` at the class's centre radius), so a contact's dashpot
    is close to the LAMMPS one before ``DampingFixer`` makes it exact (within a class the mass
    ratio is at most ((r + w) / r)^3 for class width w; across classes up to 14 % off, hence
    the fixer).

    Parameters
    ----------
    law : dict
        Output of ``law_of``.
    r_min, r_max : float
        Grain radius range [m].
    n_classes : int
        Number of size classes.
    """

    def __init__(self, law, r_min, r_max, n_classes):
        self.r_min = float(r_min)
        self.r_max = float(r_max)
        self.n = int(n_classes)
        self.ids = []
        for k in range(self.n):
            r_k = r_min + (k + 0.5) * (r_max - r_min) / self.n
            self.ids.append(self._append(law, placeholder_beta(law, grain_mass(r_k, law["density"])),
                                         f"grain{k}"))
        r_mid = 0.5 * (r_min + r_max)
        self.other = self._append(law, placeholder_beta(law, grain_mass(r_mid, law["density"])),
                                  "wheel_wall")

    @staticmethod
    def _append(law, beta, label):
        mat = FrictViscoMat(
            density=law["density"],
            frictionAngle=math.atan(law["mu"]),
            betan=beta,
            young=1.0e9,  # [Pa] unused by this law (stiffness comes from the Ip2 functor)
            poisson=0.3,  # [-] unused by this law
            label=label,
        )
        return O.materials.append(mat)

    @classmethod
    def from_scene(cls, law, r_min, r_max, n_classes):
        """The materials of a loaded scene (labels ``grain<k>`` and ``wheel_wall``)."""
        self = cls.__new__(cls)
        self.r_min, self.r_max, self.n = float(r_min), float(r_max), int(n_classes)
        labels = {mat.label: mat.id for mat in O.materials}
        try:
            self.ids = [labels[f"grain{k}"] for k in range(self.n)]
            self.other = labels["wheel_wall"]
        except KeyError as err:
            raise RuntimeError(f"scene lacks material {err}; was it built by build_bed.py?") from None
        return self

    def for_radius(self, r):
        """Material id of a grain of radius ``r`` [m]."""
        k = int((r - self.r_min) / (self.r_max - self.r_min) * self.n)
        return self.ids[min(max(k, 0), self.n - 1)]


class DampingFixer:
    """Give every new contact the exact LAMMPS normal dashpot, m_eff * gamma_n.

    Called by a PyRunner placed after the InteractionLoop and before NewtonIntegrator, every
    step.  For each contact created in this step (YADE marks none; this class marks the ones it
    has handled by setting ``cn_crit = -1``) it sets ``cn = m_eff gamma_n`` and adds the
    difference between the exact and YADE's dashpot force of this first step to both bodies,
    so the contact follows the LAMMPS law from its first force evaluation on.  The shear cap
    of that first step still uses YADE's normal force (a shear increment of one step; its
    effect is below the collision check's resolution).

    Parameters
    ----------
    gamma_n : float
        Normal damping rate used [1/s].
    """

    def __init__(self, gamma_n):
        self.gamma_n = float(gamma_n)
        self.mass = np.zeros(0)

    def refresh_masses(self):
        """Rebuild the per-body mass table [kg]; clump members carry their clump's mass.

        Call after adding or erasing bodies, and after changing a clump's mass.
        """
        mass = np.full(len(O.bodies), WALL_MASS)
        for b in O.bodies:
            if b is None:
                continue
            if b.isClumpMember:
                mass[b.id] = O.bodies[b.clumpId].state.mass
            elif b.dynamic and b.state.mass > 0:
                mass[b.id] = b.state.mass
        self.mass = mass

    def __call__(self):
        self._fix(O.interactions)

    def fix_bodies(self, ids):
        """Fix only the contacts of bodies ``ids`` (cheap; used every step for the wheel)."""
        for b in ids:
            self._fix(O.interactions.withBody(b))

    def _fix(self, interactions):
        mass = self.mass
        g = self.gamma_n
        for i in interactions:
            p = i.phys
            if p is None or p.cn_crit < 0.0:
                continue
            id1 = i.id1
            id2 = i.id2
            m1 = mass[id1]
            m2 = mass[id2]
            cn = g * m1 * m2 / (m1 + m2)
            if p.cn > 0.0:
                extra = p.normalViscous * (cn / p.cn - 1.0)  # [N] missing dashpot force
                p.normalForce = p.normalForce - extra
                p.normalViscous = p.normalViscous + extra
                O.forces.addF(id1, extra)
                O.forces.addF(id2, -extra)
            p.cn = cn
            p.cn_crit = -1.0


def install(law, gravity, dt, runners_after=(), newton_damping=0.0, verlet_distance=None,
            fixer_period=1):
    """Set the scene's engines and time step for this contact law.

    Parameters
    ----------
    law : dict
        Output of ``law_of``.
    gravity : float
        g [m/s^2], acting along -z.
    dt : float
        Time step [s].
    runners_after : sequence of PyRunner
        Runners placed after NewtonIntegrator (recorders: forces of the step are final there).
    newton_damping : float
        NewtonIntegrator's non-physical damping; 0 for every physical run (settling only).
    fixer_period : int
        Steps between damping fixes of all contacts (those of the bodies listed in
        ``__main__.WHEEL_MEMBERS`` are fixed every step).  The size-class placeholder keeps a
        contact's dashpot close before its fix; ``collision.py`` measures the effect.

    Returns
    -------
    DampingFixer
        The fixer; call its ``refresh_masses`` whenever bodies change.
    """
    fixer = DampingFixer(law["gamma_n"])
    ip2 = Ip2_FrictViscoMat_FrictViscoMat_FrictViscoPhys(
        kn=MatchMaker(algo="val", val=law["k_n"]),
        kRatio=MatchMaker(algo="val", val=law["k_t"] / law["k_n"]),
    )
    collider = InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()])
    if verlet_distance is not None:
        collider.verletDist = verlet_distance
    O.engines = [
        ForceResetter(),
        collider,
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
            [ip2],
            [Law2_ScGeom_FrictViscoPhys_CundallStrackVisco()],
        ),
        PyRunner(command="DAMPING_FIXER()", iterPeriod=int(fixer_period), label="damping_fixer"),
        PyRunner(command="DAMPING_FIXER.fix_bodies(WHEEL_MEMBERS)", iterPeriod=1,
                 label="wheel_damping_fixer"),
        NewtonIntegrator(damping=newton_damping, gravity=(0.0, 0.0, -gravity), label="newton"),
        *runners_after,
    ]
    O.dt = dt
    import __main__

    __main__.DAMPING_FIXER = fixer
    if not hasattr(__main__, "WHEEL_MEMBERS"):
        __main__.WHEEL_MEMBERS = []
    fixer.refresh_masses()
    return fixer


def grain_mass(radius, density):
    """Mass of a sphere [kg] (2D runs still give grains sphere masses, as LAMMPS does)."""
    return density * 4.0 / 3.0 * math.pi * radius**3


def analytic_collision(k_n, gamma_n, m_eff):
    """Head-on collision of the linear unclipped spring-dashpot (LAMMPS, dem.md).

    Returns
    -------
    (t_c, e_n) : contact time [s] and normal restitution [-], with
    w0^2 = k_n / m_eff, t_c = pi / sqrt(w0^2 - gamma_n^2 / 4), e_n = exp(-gamma_n t_c / 2).
    """
    w2 = k_n / m_eff - gamma_n**2 / 4.0
    if w2 <= 0:
        raise ValueError(f"overdamped pair: k_n/m_eff = {k_n / m_eff:.3g} <= gamma_n^2/4")
    t_c = math.pi / math.sqrt(w2)
    return t_c, math.exp(-gamma_n * t_c / 2.0)


def stable_dt_limit(k_n, m_min):
    """Leapfrog stability limit [s] of the stiffest pair of the lightest grains.

    omega_max = sqrt(k_n / m_eff_min) with m_eff_min = m_min / 2, limit 2 / omega_max.
    """
    return 2.0 * math.sqrt(0.5 * m_min / k_n)
