"""Another test's settled bed in other units: the bed of a scaled twin, not a new fill.

Usage: ``python3 scale_bed.py SPEC.json OUT_DIR``

SPEC.json: ``bed_file`` (the settled ``bed.npz`` of the test the twin is of, and its
``bed.json`` beside it), ``length_scale`` r and ``gravity_scale`` q (the twin's L and g over
that test's), and the twin's ``material``, ``law``, ``g`` [m/s^2] and ``L`` [m].

Lengths scale by r and times by (r/q)^1/2, so grain centres, radii and walls are multiplied by
r, velocities by (q r)^1/2 and spins by (q/r)^1/2; with the law scaled as the host scales it
(k x q r^2, gamma_n x (q/r)^1/2, same density and friction) the twin's bed is the same
dynamical state as the other test's, in its units.  Writes ``OUT_DIR/bed.npz`` and
``bed.json`` (the other bed's settling record, with the scales), as ``build_bed.py`` does.
"""
import json
import math
import os
import sys

import lmp_common as lc

REQUIRED = ("bed_file", "length_scale", "gravity_scale", "material", "law", "g", "L")


class _Root:
    """The one process that writes (no LAMMPS instance is needed to rescale a file)."""

    root = True


def main(spec_path, out_dir):
    with open(spec_path) as fh:
        spec = json.load(fh)
    missing = [k for k in REQUIRED if k not in spec]
    if missing:
        raise SystemExit(f"{spec_path}: missing field(s) {missing}; "
                         "replication.dem.specs.BedSpec writes them")
    r, q = float(spec["length_scale"]), float(spec["gravity_scale"])
    v, w = math.sqrt(q * r), math.sqrt(q / r)
    bed = lc.read_bed(spec["bed_file"])
    with open(os.path.join(os.path.dirname(spec["bed_file"]), "bed.json")) as fh:
        info = json.load(fh)
    os.makedirs(out_dir, exist_ok=True)
    meta = dict(bed["meta"], walls={k: x * r for k, x in bed["meta"]["walls"].items()},
                g=spec["g"], L=spec["L"], law=spec["law"],
                scaled={"length_scale": r, "gravity_scale": q})
    lc.write_bed(_Root(), os.path.join(out_dir, "bed.npz"), bed["x"] * r, bed["z"] * r,
                 bed["r"] * r, bed["vx"] * v, bed["vz"] * v, bed["spin"] * w, meta)
    info = dict(info, spec=spec, scaled_from=info.get("spec"),
                max_speed_m_s=info.get("max_speed_m_s", 0.0) * v)
    lc.save_atomic(_Root(), os.path.join(out_dir, "bed.json"),
                   lambda tmp: open(tmp, "w").write(json.dumps(info, indent=1)))
    lc.log(_Root(), {"event": "done", "n_grains": int(len(bed["x"])), "scaled": [r, q]})


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
