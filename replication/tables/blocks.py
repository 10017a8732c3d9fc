"""The blocks of ``paper_tables.yaml``, each validated and converted to SI (m, kg, s, rad)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ..excerpt import excerpt
from ..vocabulary import ENGINES, MODES, TIERS
from .fields import (
    TOP,
    TablesError,
    big_small,
    factor,
    integer,
    mapping,
    number,
    sequence,
    string,
)
from .records import (
    Apparatus,
    Claims,
    Dem,
    DemInputs,
    DemMaterial,
    DemPair,
    DemPairFactors,
    DemTier,
    ExperimentCounts,
    ExperimentPair,
    LugWheel,
    Modelling,
    PaperTables,
)

CM = 1e-2  # m per cm
MM = 1e-3  # m per mm
DEG = math.pi / 180.0  # rad per degree

#: The units the loader converts from, by block; the YAML must declare exactly these.
EXPECTED_UNITS = {
    "experiments": {"L": "cm", "D": "cm", "g": "m/s^2", "masses": "kg", "omegas": "deg/s"},
    "apparatus": {"spring_force": "N"},
    "dem_material": {
        "density": "kg/m^3", "k_n": "N/m", "k_t": "N/m", "gamma_n": "1/s", "mu": "1",
        "r_min": "mm", "r_max": "mm",
    },
    "dem_wheel": {"sphere_diameter": "mm", "D": "mm"},
    "dem_pairs": {"g": "m/s^2", "L": "m", "M": "kg", "omega": "rad/s"},
}

SHAPES = ("cylinder", "lug", "bar")
DEM_MODES = MODES
DEM_TIERS = TIERS
#: The DEM engines a tier may name (``modelling.dem_tiers.<tier>.engine``).
DEM_ENGINES = ENGINES
#: What a tier may choose per mode (``modelling.dem_tiers.<tier>.modes.<mode>``), with units.
DEM_MODE_CHOICES = {"stiffness_factor": "(k used / k paper)", "bed_depth_L": "L",
                    "bed_length_L": "L", "rest_hold": "sqrt(2 r_min / g)"}

#: The largest DEM time step, dt / sqrt(m_min / k_n): a collision of two of the lightest grains
#: lasts half a period, pi sqrt(m_min / (2 k_n)) = 2.2 sqrt(m_min / k_n), and must take at least
#: 10 steps (the explicit integrator itself goes unstable near 1.4).
MAX_DT_FACTOR = 0.2



def _check_units(node: Any) -> None:
    mapping(node, "units", tuple(EXPECTED_UNITS))
    for block, expected in EXPECTED_UNITS.items():
        declared = mapping(node[block], f"units.{block}", tuple(expected))
        for field, unit in expected.items():
            if str(declared[field]) != unit:
                raise TablesError(
                    f"units.{block}.{field}: the loader converts from {unit!r}, got "
                    f"{excerpt(declared[field])}; write the values in {unit}"
                )


def _experiment(node: Any, key: str) -> ExperimentPair:
    path = f"experiments.{key}"
    mapping(node, path, ("source", "shape", "L", "D", "g", "masses", "omegas"))
    masses = sequence(node["masses"], f"{path}.masses", 3, "[big, small] mass pairs in kg")
    omegas = sequence(node["omegas"], f"{path}.omegas", 4, "[big, small] speed pairs in deg/s")
    L_big, L_small = big_small(node["L"], f"{path}.L", "cm", CM)
    D_big, D_small = big_small(node["D"], f"{path}.D", "cm", CM)
    return ExperimentPair(
        key=key,
        shape=string(node["shape"], f"{path}.shape", ("cylinder", "lug")),
        L_big=L_big,
        L_small=L_small,
        D_big=D_big,
        D_small=D_small,
        g=number(node["g"], f"{path}.g", "m/s^2"),
        masses=tuple(
            big_small(m, f"{path}.masses[{i}]", "kg", 1.0) for i, m in enumerate(masses)
        ),
        omegas=tuple(
            big_small(w, f"{path}.omegas[{i}]", "deg/s", DEG) for i, w in enumerate(omegas)
        ),
        source=string(node["source"], f"{path}.source"),
    )


def _claims(node: Any) -> Claims:
    mapping(node, "claims", ("table1_slopes", "fig5_power_ratio"))
    slopes = mapping(
        node["table1_slopes"], "claims.table1_slopes", ("source", "predicted", "tolerance", "datasets")
    )
    fig5 = mapping(
        node["fig5_power_ratio"], "claims.fig5_power_ratio",
        ("source", "value", "pair", "experiment_pairs"),
    )
    string(slopes["source"], "claims.table1_slopes.source")
    string(fig5["source"], "claims.fig5_power_ratio.source")
    return Claims(
        slope_predicted=number(slopes["predicted"], "claims.table1_slopes.predicted", "1"),
        slope_tolerance=number(slopes["tolerance"], "claims.table1_slopes.tolerance", "1"),
        slope_datasets=integer(slopes["datasets"], "claims.table1_slopes.datasets"),
        fig5_power_ratio=number(fig5["value"], "claims.fig5_power_ratio.value", "1"),
        fig5_pair=string(fig5["pair"], "claims.fig5_power_ratio.pair", ("A", "B", "C")),
        fig5_experiment_pairs=integer(
            fig5["experiment_pairs"], "claims.fig5_power_ratio.experiment_pairs"
        ),
    )


def _dem_inputs(node: Any, path: str) -> DemInputs:
    mapping(node, path, ("g", "L", "M", "omega"))
    units = EXPECTED_UNITS["dem_pairs"]
    return DemInputs(**{k: number(node[k], f"{path}.{k}", units[k]) for k in ("g", "L", "M", "omega")})


def _dem(node: Any) -> Dem:
    mapping(node, "dem", ("source", "engine", "material", "wheel", "pair_factors", "pairs"))
    string(node["source"], "dem.source")
    mat = mapping(
        node["material"], "dem.material",
        ("source", "density", "k_n", "k_t", "gamma_n", "mu", "r_min", "r_max",
         "radius_distribution", "packing"),
    )
    wheel = mapping(node["wheel"], "dem.wheel", ("source", "sphere_diameter", "D", "shape"))
    string(mat["source"], "dem.material.source")
    string(wheel["source"], "dem.wheel.source")
    u = EXPECTED_UNITS["dem_material"]
    r_min = number(mat["r_min"], "dem.material.r_min", "mm") * MM
    r_max = number(mat["r_max"], "dem.material.r_max", "mm") * MM
    if r_max < r_min:
        raise TablesError(
            f"dem.material.r_max: must be >= r_min ({r_min / MM} mm), got {mat['r_max']!r}"
        )
    material = DemMaterial(
        density=number(mat["density"], "dem.material.density", u["density"]),
        k_n=number(mat["k_n"], "dem.material.k_n", u["k_n"]),
        k_t=number(mat["k_t"], "dem.material.k_t", u["k_t"]),
        gamma_n=number(mat["gamma_n"], "dem.material.gamma_n", u["gamma_n"]),
        mu=number(mat["mu"], "dem.material.mu", "(dimensionless)"),
        r_min=r_min,
        r_max=r_max,
        radius_distribution=string(mat["radius_distribution"], "dem.material.radius_distribution", ("linear",)),
        packing=string(mat["packing"], "dem.material.packing", ("planar",)),
        wheel_sphere_diameter=number(wheel["sphere_diameter"], "dem.wheel.sphere_diameter", "mm") * MM,
        D=number(wheel["D"], "dem.wheel.D", "mm") * MM,
        wheel_shape=string(wheel["shape"], "dem.wheel.shape", ("bar",)),
    )
    fac = mapping(node["pair_factors"], "dem.pair_factors", ("source", "g", "L", "M", "omega"))
    string(fac["source"], "dem.pair_factors.source")
    factors = DemPairFactors(
        **{k: factor(fac[k], f"dem.pair_factors.{k}") for k in ("g", "L", "M", "omega")},
        expressions=tuple(str(fac[k]) for k in ("g", "L", "M", "omega")),
    )
    pairs_node = mapping(node["pairs"], "dem.pairs", DEM_MODES)
    pairs = {}
    for mode in DEM_MODES:
        path = f"dem.pairs.{mode}"
        p = mapping(pairs_node[mode], path, ("source", "small", "big", "rho_tilde", "g_tilde"))
        pairs[mode] = DemPair(
            mode=mode,
            small=_dem_inputs(p["small"], f"{path}.small"),
            big=_dem_inputs(p["big"], f"{path}.big"),
            rho_tilde_quoted=number(p["rho_tilde"], f"{path}.rho_tilde", "(dimensionless)"),
            g_tilde_quoted=number(p["g_tilde"], f"{path}.g_tilde", "(dimensionless)"),
            source=string(p["source"], f"{path}.source"),
        )
    return Dem(
        material=material,
        pair_factors=factors,
        pairs=pairs,
        engine=string(node["engine"], "dem.engine"),
    )


def _dem_tier_modes(node: Any, path: str) -> dict[str, dict[str, float]]:
    mapping(node, path, (), DEM_MODES)
    out = {}
    for mode, choices in node.items():
        mapping(choices, f"{path}.{mode}", (), DEM_MODE_CHOICES)
        out[mode] = {k: number(v, f"{path}.{mode}.{k}", DEM_MODE_CHOICES[k])
                     for k, v in choices.items()}
    return out


def _dem_tier(node: Any, name: str) -> DemTier:
    path = f"modelling.dem_tiers.{name}"
    fields = ("description", "stiffness_factor", "dt_factor", "bed_length_L", "bed_depth_L",
              "duration_t_tilde", "sample_interval_t_tilde", "seeds")
    mapping(node, path, fields, ("modes", "settle_stiffness_factor", "rest_hold", "engine",
                                  "engine_version", "frame_interval_t_tilde"))
    engine = string(node.get("engine", "yade"), f"{path}.engine")
    if engine not in DEM_ENGINES:
        raise TablesError(f"{path}.engine: {engine!r} is not one of {list(DEM_ENGINES)}")
    # whether the engine needs its release named is the engine's to say (it sits above the
    # tables): replication.dem.tiers.check_engines, which check-tables runs
    version = node.get("engine_version")
    seeds = sequence(node["seeds"], f"{path}.seeds", None, "integer seeds")
    tier = DemTier(
        name=name,
        description=string(node["description"], f"{path}.description"),
        stiffness_factor=number(node["stiffness_factor"], f"{path}.stiffness_factor", "(k used / k paper)"),
        dt_factor=number(node["dt_factor"], f"{path}.dt_factor", "(dt / sqrt(m_min/k_n))"),
        bed_length_L=number(node["bed_length_L"], f"{path}.bed_length_L", "L"),
        bed_depth_L=number(node["bed_depth_L"], f"{path}.bed_depth_L", "L"),
        duration_t_tilde=number(node["duration_t_tilde"], f"{path}.duration_t_tilde", "sqrt(L/g)"),
        sample_interval_t_tilde=number(
            node["sample_interval_t_tilde"], f"{path}.sample_interval_t_tilde", "sqrt(L/g)"
        ),
        seeds=tuple(integer(s, f"{path}.seeds[{i}]", minimum=0) for i, s in enumerate(seeds)),
        modes=_dem_tier_modes(node.get("modes", {}), f"{path}.modes"),
        settle_stiffness_factor=(None if node.get("settle_stiffness_factor") is None else number(
            node["settle_stiffness_factor"], f"{path}.settle_stiffness_factor",
            "(k used / k paper)")),
        rest_hold=(None if node.get("rest_hold") is None else number(
            node["rest_hold"], f"{path}.rest_hold", "sqrt(2 r_min / g)")),
        engine=engine,
        frame_interval_t_tilde=(None if node.get("frame_interval_t_tilde") is None else number(
            node["frame_interval_t_tilde"], f"{path}.frame_interval_t_tilde", "sqrt(L/g)")),
        engine_version=None if version is None else string(str(version),
                                                             f"{path}.engine_version"),
    )
    if tier.dt_factor > MAX_DT_FACTOR:
        raise TablesError(
            f"{path}.dt_factor: must be <= {MAX_DT_FACTOR} (at least 10 steps per collision of "
            f"the lightest grains), got {tier.dt_factor:g}; the tiers use 0.025 to 0.1"
        )
    repeated = sorted({s for s in tier.seeds if tier.seeds.count(s) > 1})
    if repeated:
        raise TablesError(f"{path}.seeds: {repeated} given more than once; each seed is a bed, "
                          "so a repeat is the same run twice; list distinct seeds")
    if tier.settle_stiffness_factor is not None and not (
            tier.settle_stiffness_factor < tier.stiffness_factor):
        raise TablesError(
            f"{path}.settle_stiffness_factor: must be below stiffness_factor "
            f"({tier.stiffness_factor}), got {tier.settle_stiffness_factor}; drop it to settle "
            "beds at their own stiffness"
        )
    if tier.sample_interval_t_tilde > tier.duration_t_tilde:
        raise TablesError(
            f"{path}.sample_interval_t_tilde: must not exceed duration_t_tilde "
            f"({tier.duration_t_tilde}), got {tier.sample_interval_t_tilde}"
        )
    return tier


def _modelling(node: Any, lug: LugWheel) -> Modelling:
    keys = ("rft_xi", "standard_gravity", "wheel_length_scale", "dem_tangential_damping", "dem_tiers")
    mapping(node, "modelling", keys)
    justifications = {}
    for key in ("rft_xi", "standard_gravity", "dem_tangential_damping"):
        block = mapping(node[key], f"modelling.{key}", ("value", "justification"))
        justifications[key] = string(block["justification"], f"modelling.{key}.justification")
    lengths = mapping(node["wheel_length_scale"], "modelling.wheel_length_scale", SHAPES)
    tiers = mapping(node["dem_tiers"], "modelling.dem_tiers", DEM_TIERS)
    return Modelling(
        rft_xi=number(node["rft_xi"]["value"], "modelling.rft_xi.value", "N/m^3"),
        standard_gravity=number(
            node["standard_gravity"]["value"], "modelling.standard_gravity.value", "m/s^2"
        ),
        lug_elbow_angle=math.pi - lug.elbow_angle,
        dem_gamma_t=number(
            node["dem_tangential_damping"]["value"], "modelling.dem_tangential_damping.value",
            "1/s", positive=False,
        ),
        wheel_length_scale={
            s: string(lengths[s], f"modelling.wheel_length_scale.{s}") for s in SHAPES
        },
        dem_tiers={name: _dem_tier(tiers[name], name) for name in DEM_TIERS},
        justifications=justifications,
    )


def parse_tables(raw: Any, path: Path | str = "<memory>") -> PaperTables:
    """Validate a parsed YAML document and return it in SI units.

    Parameters
    ----------
    raw : mapping
        The document as ``yaml.safe_load`` returns it.
    path : path-like
        Where it came from (recorded on the result).

    Raises
    ------
    TablesError
        On the first malformed field, naming its YAML path.
    """
    top = ("units", "experiments", "experiment_counts", "apparatus", "lug_wheel", "claims", "dem",
           "modelling")
    mapping(raw, TOP, top)
    _check_units(raw["units"])
    exp_node = mapping(raw["experiments"], "experiments", ("A", "B", "C"))
    experiments = {key: _experiment(exp_node[key], key) for key in ("A", "B", "C")}

    counts = mapping(
        raw["experiment_counts"], "experiment_counts",
        ("source", "experiments", "repetitions", "driving_combinations_per_pair"),
    )
    string(counts["source"], "experiment_counts.source")
    experiment_counts = ExperimentCounts(
        experiments=integer(counts["experiments"], "experiment_counts.experiments"),
        repetitions=integer(counts["repetitions"], "experiment_counts.repetitions"),
        driving_combinations_per_pair=integer(
            counts["driving_combinations_per_pair"],
            "experiment_counts.driving_combinations_per_pair",
        ),
    )
    for key, pair in experiments.items():
        n = len(pair.masses) * len(pair.omegas)
        if n != experiment_counts.driving_combinations_per_pair:
            raise TablesError(
                f"experiments.{key}: {n} driving combinations, but "
                f"experiment_counts.driving_combinations_per_pair is "
                f"{experiment_counts.driving_combinations_per_pair}"
            )

    app = mapping(raw["apparatus"], "apparatus", ("source", "spring_force", "effective_gravity"))
    string(app["source"], "apparatus.source")
    apparatus = Apparatus(
        spring_force=number(app["spring_force"], "apparatus.spring_force", "N"),
        effective_gravity=string(app["effective_gravity"], "apparatus.effective_gravity"),
    )
    lug_node = mapping(
        raw["lug_wheel"], "lug_wheel", ("source", "arms", "elbow_position", "elbow_angle_deg")
    )
    string(lug_node["source"], "lug_wheel.source")
    elbow_deg = number(lug_node["elbow_angle_deg"], "lug_wheel.elbow_angle_deg", "deg")
    if elbow_deg > 180:
        raise TablesError(f"lug_wheel.elbow_angle_deg: must be <= 180 deg, got {elbow_deg!r}")
    position = number(lug_node["elbow_position"], "lug_wheel.elbow_position", "(fraction of L)")
    if position >= 1:
        raise TablesError(f"lug_wheel.elbow_position: must be < 1 (a fraction of L), got {position!r}")
    lug = LugWheel(
        arms=integer(lug_node["arms"], "lug_wheel.arms"),
        elbow_position=position,
        elbow_angle=elbow_deg * DEG,
    )
    return PaperTables(
        experiments=experiments,
        experiment_counts=experiment_counts,
        apparatus=apparatus,
        lug_wheel=lug,
        claims=_claims(raw["claims"]),
        dem=_dem(raw["dem"]),
        modelling=_modelling(raw["modelling"], lug),
        path=Path(path),
    )
