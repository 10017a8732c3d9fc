"""Step rate of a settled bed under the contact-law variants (``nox -s bench``).

Usage (inside YADE): ``yade -n -j1 -x bench_step_rate.py SPEC.json OUT_DIR``

SPEC.json: ``bed_file``, ``gamma_n`` (used, 1/s), ``steps`` per variant.  Variants: the damping
fix every step, every 5 steps (the runs' default) and off (YADE's placeholder dashpot).  Writes
``OUT_DIR/bench.json``: steps/s and particle-steps/s per variant, grain and contact counts.
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir

import contact_law  # noqa: E402
from yade import O  # noqa: E402

import __main__  # noqa: E402


def main(spec_path, out_dir):
    with open(spec_path) as fh:
        spec = json.load(fh)
    O.load(spec["bed_file"])
    fixer = contact_law.DampingFixer(spec["gamma_n"])
    fixer.refresh_masses()
    __main__.DAMPING_FIXER = fixer
    __main__.WHEEL_MEMBERS = []
    runner = [e for e in O.engines if e.label == "damping_fixer"][0]
    grains = sum(1 for b in O.bodies if b is not None and b.dynamic)
    out = {"grains": grains, "variants": {}}
    for name, period, dead in (("fix every step", 1, False), ("fix every 5 steps", 5, False),
                               ("no fix", 1, True)):
        runner.iterPeriod = period
        runner.dead = dead
        t0 = time.time()
        O.run(int(spec["steps"]), True)
        wall = time.time() - t0
        rate = spec["steps"] / wall
        out["variants"][name] = {"steps_per_s": rate, "particle_steps_per_s": rate * grains}
    out["contacts"] = O.interactions.countReal()
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "bench.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
