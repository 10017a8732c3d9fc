# Every number of Slonaker et al., "General scaling relations for locomotion in granular media",
# Phys. Rev. E 95, 052901 (2017), doi:10.1103/PhysRevE.95.052901, in the paper's own units.
#
# `replication.tables` is the only reader: it checks every key, type and sign and converts to SI
# once, at load (`python -m replication check-tables` validates this file and prints how exactly
# the rounded numbers satisfy the scaling). Quantities are stored in the units named under
# `units:`; the loader refuses a file whose declared units differ from the ones it converts.
#
# Every top-level key but `modelling:` holds the paper's numbers, each block with its `source`.
# Choices this package makes that are not the paper's numbers live under `modelling:`, each with
# a one-line why and a pointer to its decision in docs/decisions.md (the history is there).

units:
  experiments: {L: cm, D: cm, g: m/s^2, masses: kg, omegas: deg/s}
  apparatus: {spring_force: N}
  dem_material: {density: kg/m^3, k_n: N/m, k_t: N/m, gamma_n: 1/s, mu: "1", r_min: mm, r_max: mm}
  dem_wheel: {sphere_diameter: mm, D: mm}
  dem_pairs: {g: m/s^2, L: m, M: kg, omega: rad/s}

# Table I. Each pair: [big, small]. The 3 mass pairs x 4 angular-speed pairs (Cartesian
# product) give 12 driving combinations per wheel pair; 36 in all.
experiments:
  A:
    source: "Table I, row Pair A; Fig. 3(a)"
    shape: cylinder
    L: [12.50, 8.08]
    D: [15, 15]
    g: 3.71
    masses: [[35.9, 14.9], [42.2, 17.6], [45.7, 19.0]]
    omegas: [[14.0, 17.4], [17.0, 21.2], [20.0, 24.9], [23.0, 28.6]]
  B:
    source: "Table I, row Pair B; Fig. 3(b)"
    shape: lug
    L: [11.25, 7.50]
    D: [14, 14]
    g: 1.31
    masses: [[30.2, 13.4], [34.9, 15.5], [39.7, 17.6]]
    omegas: [[14.0, 17.1], [17.0, 20.8], [20.0, 24.5], [23.0, 28.2]]
  C:
    source: "Table I, row Pair C; Fig. 3(c)"
    shape: lug
    L: [11.25, 9.00]
    D: [14, 10]
    g: 1.31
    masses: [[29.3, 13.4], [34.0, 15.5], [38.6, 17.6]]
    omegas: [[14.0, 15.6], [17.0, 19.0], [20.0, 22.4], [23.0, 25.7]]

experiment_counts:
  source: "Sec. Experiments: 288 experiments, four repetitions of each test"
  experiments: 288
  repetitions: 4
  driving_combinations_per_pair: 12

apparatus:
  source: "Sec. Experiments, Fig. 2 and Eq. (6)"
  spring_force: 66.7          # F_c of the SDP/SI Neg'ator constant-force spring
  effective_gravity: "g = (M_T g_e - M_p g_e - F_c) / (M_T + M_p)"   # Eq. (6); M = M_T + M_p

lug_wheel:
  source: "Sec. Experiments: four arms, an elbow half way down their lengths bent 150 deg"
  arms: 4
  elbow_position: 0.5         # fraction of the arm length from the hub
  elbow_angle_deg: 150        # the included angle at the elbow

claims:
  table1_slopes:
    source: "Sec. Experiments: best-fit slopes of all six datasets of Fig. 4 within 3 % of 1"
    predicted: 1.0
    tolerance: 0.03
    datasets: 6
  fig5_power_ratio:
    source: "Sec. Experiments, Fig. 5: the dimensional powers differ by a factor of 2.45 for each pair"
    value: 2.45
    pair: C
    experiment_pairs: 2

dem:
  source: "Sec. Potential Extraplanetary Applications"
  engine: "LAMMPS, pair_style gran/hooke/history (Ref. plimpton1995fast)"
  material:
    source: "Sec. Potential Extraplanetary Applications, first DEM paragraph"
    density: 2500
    k_n: 16411
    k_t: 4689
    gamma_n: 184835
    mu: 0.4
    r_min: 0.254
    r_max: 0.381
    radius_distribution: linear     # "a linearly distributed radius": uniform in [r_min, r_max]
    packing: planar                 # "effectively 2D ... a planar packing of polydisperse spheres"
  wheel:
    source: "Sec. Potential Extraplanetary Applications: coplanar 0.8 mm particles, a fully rough bar"
    sphere_diameter: 0.8
    D: 0.8
    shape: bar                      # rotating about its centre; L is the bar's length
  pair_factors:
    source: "Sec. Potential Extraplanetary Applications: (g_b, L_b, M_b, omega_b) from the small test"
    g: "4"
    L: "4/3"
    M: "16/9"
    omega: "sqrt(3)"
  pairs:
    walking:
      source: "Fig. 6 caption and text"
      small: {g: 9.8, L: 0.0168, M: 12.7e-6, omega: 6.28}
      big: {g: 39.2, L: 0.0224, M: 22.4e-6, omega: 10.9}
      rho_tilde: 44.4
      g_tilde: 14.8
    trudging:
      source: "Fig. 7 caption and text"
      small: {g: 9.8, L: 0.0168, M: 127.0e-6, omega: 6.28}
      big: {g: 39.2, L: 0.0224, M: 224.0e-6, omega: 10.9}
      rho_tilde: 4.44
      g_tilde: 14.8
    skipping:
      source: "Fig. 8 caption and text"
      small: {g: 9.8, L: 0.0168, M: 42.2e-6, omega: 62.8}
      big: {g: 39.2, L: 0.0224, M: 75.0e-6, omega: 109}
      rho_tilde: 13.4
      g_tilde: 0.148

modelling:
  rft_xi:
    value: 2.02e+6              # N/m^3 (2.02 N/cm^3); docs/decisions.md#rft-xi
    justification: >-
      The paper does not publish xi for its Quikrete sand. 2.02 N/cm^3 is the value Agarwal et al.,
      J. Terramechanics 85:1-14 (2019), list for the same lab's sand (MIT Robotic Mobility Group,
      "MS"). The scaling collapse does not depend on it (Eq. 1: xi enters only via xi D L^2 / (M g),
      which a scaled pair keeps equal); the Fig. 4 report shows the slopes at xi/2 and 2 xi.
  standard_gravity:
    value: 9.80665              # m/s^2, g_e of Eq. (6); docs/decisions.md#standard-gravity
    justification: "The paper does not state g_e; the conventional standard gravity is used."
  wheel_length_scale:
    cylinder: "L is the radius (Fig. 1(b))"
    lug: "L is an arm's length from the hub centre (Fig. 1(c)); see rft_model.shapes"
    bar: "L is the bar's length (Sec. Potential Extraplanetary Applications)"
  dem_tangential_damping:
    value: 0.0                  # gamma_t [1/s]; docs/decisions.md#tangential-damping
    justification: >-
      The paper states k_t but not gamma_t. LAMMPS gran/hooke/history with dampflag 0 and the
      classic granular set-ups of that lineage use no tangential dashpot.
  dem_tiers:
    # Numerical tiers of the DEM runs; what each field means and why: docs/decisions.md#dem-tiers.
    # why dt_factor 0.025: the collision check passes within 2 % there (docs/decisions.md#dem-tiers)
    smoke:
      description: "CI: every run well under a minute; checks the pipeline, not the physics"
      stiffness_factor: 0.01
      dt_factor: 0.1
      bed_length_L: 3.0
      bed_depth_L: 0.3
      duration_t_tilde: 0.5
      sample_interval_t_tilde: 0.05
      seeds: [1]
    quick:
      description: "default of `nox -s figures`; all six runs in at most 90 min on 2 cores; chosen from the fidelity study (figures/REPORT.md, issue 5)"
      # base numbers (skipping's): why: docs/decisions.md#base-numbers-skippings
      stiffness_factor: 0.002   # why: within the seed noise of f = 0.1 over the ladder's 3 t~
      dt_factor: 0.025
      bed_length_L: 3.0
      bed_depth_L: 1.0          # why: the 0.7 L seed-1 small bed does not settle by build_bed.py
      duration_t_tilde: 16.0
      sample_interval_t_tilde: 0.05
      seeds: [1]
      modes:
        # why f = 0.02: no f beats it over one half turn; beds held: the small one collapses as
        # built (docs/decisions.md#walking-f--002-beds-held-at-rest)
        walking: {stiffness_factor: 0.02, rest_hold: 5.0}
        # why f = 0.02: f = 0.002 overlaps the big bar 21 % of a grain, 8-14 % low in <P~>
        # (docs/decisions.md#trudging-f--002-on-07-l-beds)
        trudging: {stiffness_factor: 0.02, bed_depth_L: 0.7}
        # why base numbers, held: f = 0.02 is past the budget and within a half turn's scatter
        # (docs/decisions.md#skipping-the-base-numbers-beds-held-at-rest)
        skipping: {rest_hold: 5.0}
    paper:
      description: "the paper's engine (LAMMPS gran/hooke/history) at the paper's stiffness exactly; Figs. 6-8's replication (docs/paper_tier.md)"
      engine: lammps
      engine_version: "20210929"
      stiffness_factor: 1.0
      dt_factor: 0.025
      bed_length_L: 3.0
      bed_depth_L: 1.0
      rest_hold: 5.0
      duration_t_tilde: 30.0
      sample_interval_t_tilde: 0.05
      frame_interval_t_tilde: 0.1
      # why four: the seed-level overlap test needs three or more per size to decide most rows (docs/statistics.md)
      seeds: [1, 2, 3, 4]
      modes:
        # why 2 L: on 1 L beds the trudging bar sinks to the floor (docs/decisions.md#trudging-at-the-paper-tier-2-l-beds)
        trudging: {bed_depth_L: 2.0}
    paper_yade:
      description: "YADE at the paper's stiffness and damping; the naive baseline of nox -s bench, cluster-scale, resumable (about 3.6e11 particle-steps per run: days per run here)"
      stiffness_factor: 1.0
      # why: a bed does not settle from a fill at f = 1 (docs/decisions.md#paper-yade-settling)
      settle_stiffness_factor: 0.1
      dt_factor: 0.025
      bed_length_L: 6.0
      bed_depth_L: 2.0
      duration_t_tilde: 40.0
      sample_interval_t_tilde: 0.05
      seeds: [1]
