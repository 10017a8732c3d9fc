"""The knobs of a DEM pair: every field a variant may set, declared once.

A knob is one row of ``KNOBS``: its name (the keyword of ``tiers.run_specs`` and of a
:class:`~replication.dem.variants.Variant`), its command-line name (``--set FLAG=VALUE``), the
values it accepts, its tag in a dataset's name, its words in a dataset's title, what it
changes in both run specs of the pair and, for a knob a study compares, how to read its value
back from a spec.  A value of ``None`` keeps the tier's; a knob not named
is the tier's.  Adding a knob is adding a row; its tag joins the names in the table's order.

The pair knobs (the first six) tag the datasets they make; then come the numerical choices
of the fidelity ladder (``replication.dem.fidelity``), and last the inputs the extreme cases
(``replication.dem.extremes``) move far from the paper's; each of those two writes one dataset.

A knob's own check takes any finite value of the right sign; how far each may go is bounded on
the run it makes (``replication.dem.bounds``: particle-steps, the bar's motion per step, its
loads, the result's size), where each bound is derived.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rft_model.inputs import number_from_text

from ..scaling import scaled_twin
from .bounds import MAX_SEED
from .specs import BedWindow, WheelRunSpec


@dataclass(frozen=True)
class Knob:
    """One field a variant of a pair may set.

    Attributes
    ----------
    name : str
        Keyword of ``tiers.run_specs`` and of a variant.
    flag : str
        Its name on the command line, ``--set FLAG=VALUE``.
    parse : callable
        Text of the command line -> value.
    ok : callable
        value -> whether it is accepted.
    need : str
        What to give instead, for the error naming the knob.
    tag, words : callable
        value -> its tag in the dataset's name, its words in the dataset's title.
    apply : callable
        (value, the tier's spec, the overrides so far) -> {"contact.FIELD" | "bed.FIELD" |
        "run.FIELD": new value}.
    read : callable or None
        A run spec -> the knob's value in it (the tier's own value, for the pair a study sets
        its variants beside); None for a knob no study compares.
    on_pair : callable or None
        (value, {size: WheelRunSpec} with every per-size change made) -> the pair, for a knob
        that sets one test from the other (the twins); None for a knob of each test alone.
    """

    name: str
    flag: str
    parse: Callable[[str], Any]
    ok: Callable[[Any], bool]
    need: str
    tag: Callable[[Any], str]
    words: Callable[[Any], str]
    apply: Callable[[Any, WheelRunSpec, dict], dict]
    read: Callable[[WheelRunSpec], Any] | None = None
    on_pair: Callable[[Any, dict], dict] | None = None

    def check(self, value) -> None:
        """Raise ``ValueError`` naming the knob when ``value`` is not one it accepts."""
        try:
            good = self.ok(value)
        except TypeError:
            good = False
        if not good:
            raise ValueError(f"{self.name}: {value!r}; {self.need}")


def _finite(lo: float, strict: bool) -> Callable[[Any], bool]:
    return lambda v: math.isfinite(v) and (v > lo if strict else v >= lo)


def _real(text: str) -> float:
    """A knob's number as typed (``number_from_text``: ``9_81`` is no number)."""
    return number_from_text(text)


def _whole(text: str) -> int:
    return number_from_text(text, integer=True)


def _window(text: str):
    """``fixed`` or ``BEHIND/AHEAD/SEGMENT`` [L] -> the window knob's value."""
    if text == "fixed":
        return text
    behind, ahead, segment = (_real(x) for x in text.split("/"))
    return BedWindow(behind_L=behind, ahead_L=ahead, segment_L=segment)


def _duration(v, base, got) -> dict:
    d = float(v)
    return {"run.duration_t_tilde": d, "run.snapshot_t_tilde": (0.25 * d, 0.5 * d, 0.75 * d, d)}


def _snapshots(v, base, got) -> dict:
    d = got.get("run.duration_t_tilde", base.duration_t_tilde)
    return {"run.snapshot_t_tilde": tuple(f * d for f in v)}


def _gravity(v, base, got) -> dict:
    """The scaled twin at gravity ``v`` [m/s^2] with the same grains and bar (q = v / g,
    r = s = 1): omega' = sqrt(q) omega."""
    twin = scaled_twin(g=base.bed.g, L=base.bed.L, M=got.get("run.M", base.M),
                       D=base.sphere_diameter, omega=got.get("run.omega", base.omega),
                       q=v / base.bed.g, r=1.0, s=1.0)
    return {"bed.g": twin.g, "run.M": twin.M, "run.omega": twin.omega}


def _grains(v, base, got) -> dict:
    """Grains ``v`` times the tier's size in both tests (same density and law)."""
    c = base.bed.contact
    return {"contact.r_min": v * c.r_min, "contact.r_max": v * c.r_max}


#: The big tests a pair may have (``twin`` knob): the paper's own, or a twin of the small test.
TWINS = ("paper", "exact", "law-similar")


def _twin(v, pair) -> dict:
    """The pair with its big test replaced by a twin of its small one (q = g_b / g_s,
    r = L_b / L_s, the big test's g, L and a pull of the same F_d / (M g)).

    - ``"exact"``: the small test with every input rescaled: its own settled bed with positions
      x r (``BedSpec.scaled_to``: radii x r, k_n and k_t x q r^2, gamma_n x (q/r)^1/2, so dt x
      (r/q)^1/2), the bar's spheres x r, M x r^3 and omega x (q/r)^1/2.  The same dynamical
      system in other units: its dimensionless outputs are the small test's up to round-off.
    - ``"law-similar"``: the paper's big test (its grains, bar and M, its own bed) with the
      small test's law scaled by the gravity, k_n and k_t x q and gamma_n x q^1/2, which keeps
      k_n / (rho_s g d^2), gamma_n (d / g)^1/2 and the restitution of the small test.
    - ``"paper"``: the paper's big test, as the tier has it (the pair unchanged).
    """
    if v == "paper":
        return pair
    small, big = pair["small"], pair["big"]
    q, r = big.bed.g / small.bed.g, big.bed.L / small.bed.L
    if v == "exact":
        M = small.M * r**3
        twin = dataclasses.replace(
            big, bed=small.bed.scaled_to(big.bed.g, big.bed.L), M=M,
            sphere_diameter=small.sphere_diameter * r, omega=small.omega * math.sqrt(q / r),
            drawbar_force=small.drawbar_ratio * M * big.bed.g)
    else:
        sc = small.bed.contact
        contact = dataclasses.replace(big.bed.contact, k_n=sc.k_n * q, k_t=sc.k_t * q,
                                      gamma_n=sc.gamma_n * math.sqrt(q))
        twin = dataclasses.replace(big, bed=dataclasses.replace(big.bed, contact=contact))
    return {"small": small, "big": twin}


KNOBS: tuple[Knob, ...] = (
    Knob("drawbar_ratio", "pull", _real, _finite(0.0, False),
         "give F_d / (M g) as a finite number >= 0",
         lambda v: f"_pull{v:g}" if v else "", lambda v: f"pulled back by F_d = {v:g} M g",
         lambda v, b, _: {"run.drawbar_force": v * b.M * b.bed.g},
         lambda s: s.drawbar_force / (s.M * s.bed.g)),
    Knob("seed", "seed", _whole, lambda v: isinstance(v, int) and 0 <= v <= MAX_SEED,
         "give the bed's random seed as a whole number from 0 to 2^53, or None for the tier's",
         lambda v: f"_seed{v}", lambda v: f"bed seed {v}", lambda v, b, _: {"bed.seed": v},
         lambda s: s.bed.seed),
    Knob("stiffness_factor", "stiffness", _real, _finite(0.0, True),
         "give k used / k paper as a finite number > 0 (1 = the paper's contacts), or None for "
         "the tier's",
         lambda v: f"_f{v:g}", lambda v: f"stiffness factor {v:g}",
         lambda v, b, _: {"contact.stiffness_factor": float(v)},
         lambda s: s.bed.contact.stiffness_factor),
    Knob("bed_depth_L", "depth", _real, _finite(0.0, True),
         "give the bed's depth in units of L as a finite number > 0, or None for the tier's",
         lambda v: f"_d{v:g}", lambda v: f"beds {v:g} L deep",
         lambda v, b, _: {"bed.depth_L": float(v)}, lambda s: s.bed.depth_L),
    Knob("rest_hold", "hold", _real, _finite(0.0, False),
         "give the hold in units of sqrt(2 r_min / g) as a finite number >= 0 (0: beds as "
         "built), or None for the tier's",
         lambda v: f"_hold{v:g}" if v else "_asbuilt",
         lambda v: f"beds held at rest for {v:g} sqrt(2 r_min / g)" if v else "beds as built",
         lambda v, b, _: {"bed.rest_hold": float(v) or None},
         lambda s: s.bed.rest_hold or 0.0),
    Knob("duration_t_tilde", "duration", _real, _finite(0.0, True),
         "give the run length in t_tilde as a finite number > 0, or None for the tier's",
         lambda v: f"_t{v:g}", lambda v: f"{v:g} t_tilde long", _duration,
         lambda s: s.duration_t_tilde),
    Knob("grain_scale", "grains", _real, _finite(0.0, True),
         "give the grains' size over the tier's as a finite number > 0",
         lambda v: f"_grains{v:g}", lambda v: f"grains {v:g} times the size", _grains),
    Knob("twin", "twin", str, lambda v: v in TWINS,
         f"give the big test as one of {list(TWINS)}",
         lambda v: {"paper": "", "exact": "_twin", "law-similar": "_lawsim"}[v],
         lambda v: {"paper": "the paper's big test",
                    "exact": "the big test the exact twin of the small one",
                    "law-similar": "the big test's law similar to the small one's"}[v],
         lambda v, b, _: {}, lambda s: "paper", _twin),
    # the fidelity ladder's numerical choices
    Knob("dt_factor", "dt", _real, _finite(0.0, True),
         "give dt / sqrt(m_min / k) as a finite number > 0",
         lambda v: f"_dt{v:g}", lambda v: f"step factor {v:g}",
         lambda v, b, _: {"contact.dt_factor": v}),
    Knob("bed_length_L", "length", _real, _finite(0.0, True),
         "give the settled bed's length in units of L as a finite number > 0",
         lambda v: f"_len{v:g}", lambda v: f"beds {v:g} L long",
         lambda v, b, _: {"bed.length_L": v}),
    Knob("window", "window", _window, lambda v: v == "fixed" or isinstance(v, BedWindow),
         "give BEHIND/AHEAD/SEGMENT in units of L, or fixed",
         lambda v: "_fixed" if v == "fixed" else f"_w{v.behind_L:g}-{v.ahead_L:g}",
         lambda v: "a fixed bed" if v == "fixed" else
         f"a window {v.behind_L:g} L behind, {v.ahead_L:g} L ahead",
         lambda v, b, _: {"run.window": None if v == "fixed" else v}),
    Knob("stiffened_from", "settled-at", _real, _finite(0.0, False),
         "give the stiffness factor the beds settled at before they were stiffened (0: their "
         "own)",
         lambda v: f"_from{v:g}", lambda v: f"beds stiffened from f = {v:g}",
         lambda v, b, _: {"bed.stiffened_from": v or None}),
    Knob("settle_step_factor", "settle-step", _real, _finite(0.0, False),
         "give the settling step in units of sqrt(m_min / k) (0: the default)",
         lambda v: f"_ss{v:g}", lambda v: f"settling step {v:g}",
         lambda v, b, _: {"bed.settle_step_factor": v or None}),
    Knob("sample_interval_t_tilde", "sample", _real, _finite(0.0, True),
         "give the sample interval in t_tilde as a finite number > 0",
         lambda v: f"_s{v:g}", lambda v: f"sampled every {v:g} t_tilde",
         lambda v, b, _: {"run.sample_interval_t_tilde": v}),
    Knob("snapshots", "snapshots", lambda t: tuple(_real(x) for x in t.split(",")),
         lambda v: len(v) > 0 and all(0.0 <= f <= 1.0 for f in v),
         "give the snapshots as fractions of the run, 0 to 1",
         lambda v: "_snap" + "-".join(f"{f:g}" for f in v),
         lambda v: "snapshots at " + ", ".join(f"{f:g}" for f in v) + " of the run",
         _snapshots),
    # the extreme cases' inputs
    Knob("mass_factor", "mass", _real, _finite(0.0, True),
         "give M used / M of the pair as a finite number > 0",
         lambda v: f"_m{v:g}", lambda v: f"{v:g} times the mass",
         lambda v, b, _: {"run.M": v * b.M}),
    Knob("omega_factor", "omega", _real, _finite(0.0, True),
         "give omega used / omega of the pair as a finite number > 0",
         lambda v: f"_om{v:g}", lambda v: f"{v:g} times omega",
         lambda v, b, _: {"run.omega": v * b.omega}),
    Knob("gravity", "gravity", _real, _finite(0.0, True),
         "give the twin's gravity in m/s^2 as a finite number > 0",
         lambda v: f"_g{v:g}", lambda v: f"the scaled twin at g = {v:g} m/s^2", _gravity),
)
BY_NAME = {k.name: k for k in KNOBS}
BY_FLAG = {k.flag: k for k in KNOBS}


def set_knobs(values: dict) -> list[tuple[Knob, Any]]:
    """[(knob, value)] of the knobs ``values`` sets (not None), checked, in ``KNOBS`` order."""
    unknown = sorted(set(values) - set(BY_NAME))
    if unknown:
        raise ValueError(f"variant: {unknown} not among {list(BY_NAME)}; name a knob of "
                         "replication.dem.knobs.KNOBS")
    out = [(k, values[k.name]) for k in KNOBS if values.get(k.name) is not None]
    for k, v in out:
        k.check(v)
    return out


def apply(pair: dict, values: dict) -> dict:
    """``pair`` ({size: WheelRunSpec} of the tier) with the knobs of ``values`` set."""
    chosen = set_knobs(values)
    out = {}
    for size, base in pair.items():
        got: dict = {}
        for knob, v in chosen:
            got.update(knob.apply(v, base, got))
        part = {w: {k.split(".", 1)[1]: v for k, v in got.items() if k.startswith(w + ".")}
                for w in ("contact", "bed", "run")}
        contact = dataclasses.replace(base.bed.contact, **part["contact"])
        bed = dataclasses.replace(base.bed, contact=contact, **part["bed"])
        out[size] = dataclasses.replace(base, bed=bed, **part["run"])
    for knob, v in chosen:
        if knob.on_pair is not None:
            out = knob.on_pair(v, out)
    return out


def name_tags(values: dict) -> str:
    """The tags of the knobs ``values`` sets, in ``KNOBS`` order ("" for none)."""
    return "".join(k.tag(v) for k, v in set_knobs(values))


def words(values: dict) -> str:
    """The knobs ``values`` sets, in words ("" for none), e.g. "stiffness factor 0.02, beds
    1 L deep"."""
    return ", ".join(k.words(v) for k, v in set_knobs(values) if k.name != "drawbar_ratio" or v)


def dataset_path(data_dir: Path | str, mode: str, tier: str, **values) -> Path:
    """``dem_<mode><tags>_<tier>.nc``: the tags of the knobs set (``name_tags``), e.g.
    ``dem_trudging_pull0.1_quick.nc`` or ``dem_walking_f0.05_d0.7_quick.nc``."""
    return Path(data_dir) / f"dem_{mode}{name_tags(values)}_{tier}.nc"


def parse_settings(items) -> dict:
    """``{knob name: value}`` of command-line ``FLAG=VALUE`` items (``--set``)."""
    out = {}
    for item in items:
        flag, sep, text = item.partition("=")
        knob = BY_FLAG.get(flag.strip())
        if not sep or knob is None:
            raise ValueError(f"--set {item!r}: write NAME=VALUE with NAME one of "
                             f"{list(BY_FLAG)}, e.g. --set stiffness=0.1")
        try:
            value = knob.parse(text.strip())
        except ValueError:
            raise ValueError(f"--set {item!r}: {text!r} is not a value of {flag}; "
                             f"{knob.need}") from None
        knob.check(value)
        if knob.name in out:
            raise ValueError(f"{knob.flag}: given twice ({out[knob.name]!r} and "
                             f"{value!r}); give each knob once")
        out[knob.name] = value
    return out
