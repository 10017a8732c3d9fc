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
# its justification.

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
    value: 2.02e+6              # N/m^3 (2.02 N/cm^3)
    justification: >-
      The paper does not publish xi for its Quikrete sand. 2.02 N/cm^3 is the value Agarwal et al.,
      J. Terramechanics 85:1-14 (2019), list for the same lab's sand (MIT Robotic Mobility Group,
      "MS"). The scaling collapse does not depend on it (Eq. 1: xi enters only via xi D L^2 / (M g),
      which a scaled pair keeps equal); the Fig. 4 report shows the slopes at xi/2 and 2 xi.
  standard_gravity:
    value: 9.80665              # m/s^2, g_e of Eq. (6)
    justification: "The paper does not state g_e; the conventional standard gravity is used."
  wheel_length_scale:
    cylinder: "L is the radius (Fig. 1(b))"
    lug: "L is an arm's length from the hub centre (Fig. 1(c)); see rft_model.shapes"
    bar: "L is the bar's length (Sec. Potential Extraplanetary Applications)"
  dem_tangential_damping:
    value: 0.0                  # gamma_t [1/s]
    justification: >-
      The paper states k_t but not gamma_t. LAMMPS gran/hooke/history with dampflag 0 and the
      classic granular set-ups of that lineage use no tangential dashpot.
  dem_tiers:
    # Numerical tiers of the DEM runs. stiffness_factor scales k_n and k_t (damping rescaled so
    # every pair keeps the paper's restitution); dt_factor is dt / sqrt(m_min / k_n_used);
    # bed sizes are in units of the wheel's L, so a pair's big bed is r = 4/3 times larger.
    # The bed is a moving window around the wheel (replication/dem/tiers.py: 1 L behind, >= 2 L
    # ahead), so bed_length_L is the settled bed that feeds it, not the distance travelled.
    # dt_factor 0.025: the collision check passes within 2 % (0.03 fails the r_max-bar pair).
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
      # the base numbers, skipping's (walking and trudging override the stiffness below):
      # f = 0.002 moved walking's <P~>, <V~> within the seed noise of the f = 0.1 reference
      # over the ladder's 3 t~, though the whole 16 t~ pair parts there (walking below). The
      # 1.0 L bed: the 0.7 L bed of seed 1 (small) does not settle by build_bed.py's
      # criterion, and 1.0 L changed the means within the noise.
      stiffness_factor: 0.002
      dt_factor: 0.025
      bed_length_L: 3.0
      bed_depth_L: 1.0
      duration_t_tilde: 16.0
      sample_interval_t_tilde: 0.05
      seeds: [1]
      modes:
        # walking: at f = 0.002 the big <P~> is 2.4x the small one's, all of it in the stall phase
        # (t~ 10-12) where the big bar sinks deeper into its softer bed (overlaps 4-7x the small
        # test's in grain diameters); the same pair at f = 0.02 gave <P~_b>/<P~_s> = 0.989 and
        # closed that phase, at 3.2x the steps, on beds as built (the small one flowing, below);
        # on beds held at rest it gives 1.80 and 1.30 on seed 2, its stall phase still the widest
        # (REPORT.md, "DEM pairs against contact stiffness" and "run-to-run noise"), and 2.04 over
        # two half turns (30 t~: 1.81, 2.21; "DEM pairs run longer than the tier"). At f = 0.1
        # on held beds it gives 0.929 (means 0.025 of the RMS apart) and V~ 1.150 (one seed);
        # f = 0.05 on 0.7 L held beds (within the 90 min with trudging there too) gives 0.434
        # and V~ 1.096: the one-half-turn ratio does not converge with f, so f stays 0.02.
        # Its beds are held at rest (rest_hold, units of sqrt(2 r_min / g); yade_scripts/rest_bed.py):
        # the small bed as built, run undamped, collapsed by itself (up to 22 mm/s, 767 of 2098
        # grains above v_tol within 40,000 steps; README, Known problems). 5 units are 36 ms at
        # 9.8 m/s^2, past the 23 ms of that check; its first grain passed v_tol after 2.3 ms.
        walking: {stiffness_factor: 0.02, rest_hold: 5.0}
        # trudging: at f = 0.002 the heavy bar's weight overlaps its contacts by 21 % of a grain
        # diameter (big) against 3 % (small) and the big <P~> is 8-14 % low on every variant;
        # f = 0.02 brings it within the noise over the ladder's 3 t~ (overlap 2.1 %). Over the whole
        # 16 t~ it gives 1.28 (1.10 on seed 2), and f = 0.1 gives 1.030 (seed 1, 53-55 min per run,
        # past the budget with the other four runs; REPORT.md, "DEM pairs against contact stiffness").
        # f = 0.05 on beds held at rest (its big bed does not settle as built) gives 0.825 and
        # V~ 0.585, no closer to 1 than 0.02's 1.28.
        trudging: {stiffness_factor: 0.02, bed_depth_L: 0.7}
        # skipping is not in the study and keeps the base numbers: its bar's tip impact overlaps
        # 25 % (big) against 11 % (small) of a grain diameter at f = 0.002; f = 0.02 gives
        # 8 % / 3.5 % at 3.2x the steps: 186 core-min for the six runs at 1.2e6 particle-steps/s
        # (93 min on two cores, past the budget), 2.2 h of one core at the 1.7e6 of nox -s bench
        # (66 min). Run once at f = 0.02 (REPORT.md, "DEM pairs against contact stiffness"):
        # 1.050 in power and 1.254 in velocity over the one steady half turn, against 0.829 and
        # 1.151 here: 1.1 and 1.2 times a half turn's scatter apart (0.20, 0.085 at f = 0.002).
        # Its beds are held at rest as walking's are (the same beds as the walking pair's at
        # f = 0.002, which held at their first try). Its 16 t~ leave one steady
        # half turn of 1.2 t~ after the transient of 15; over 30 t~ (twelve) the pair gives
        # 0.916 in power and 0.989 in velocity (REPORT.md, "DEM pairs run longer than the tier").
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
      seeds: [1, 2]
    paper_yade:
      description: "YADE at the paper's stiffness and damping; the naive baseline of nox -s bench, cluster-scale, resumable (about 3.6e11 particle-steps per run: days per run here)"
      stiffness_factor: 1.0
      # a bed does not settle from a fill at f = 1 within any affordable budget; it settles at
      # f = 0.1 and is then stiffened to f = 1 (yade_scripts/stiffen_bed.py)
      settle_stiffness_factor: 0.1
      dt_factor: 0.025
      bed_length_L: 6.0
      bed_depth_L: 2.0
      duration_t_tilde: 40.0
      sample_interval_t_tilde: 0.05
      seeds: [1]
