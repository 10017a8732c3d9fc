"""Turn an engine-neutral bed file (``bed.npz``) into a YADE bed that ``bar_wheel.py`` loads.

Usage (inside YADE): ``yade -n -x import_bed.py SPEC.json OUT_DIR``

SPEC.json: ``bed_file`` (a ``bed.npz``: grain x, z, r [m], velocities vx, vz [m/s], spins about
+y [rad/s] in the package's frame, walls ``rear``, ``front``, ``floor`` [m] in its ``meta``),
``material``, ``law`` (k_n, k_t, gamma_n, mu, scaled by the host), ``dt`` [s], ``g`` [m/s^2] and ``n_size_classes``, as the
other bed scripts read them.  Nothing is settled or moved: the grains, walls and velocities are
the file's, so a run in YADE and one in LAMMPS start from the same state (neither keeps the
tangential contact history, which the file does not hold).  Output: ``OUT_DIR/bed.yade.gz``
and ``OUT_DIR/bed.json`` (``settled``: the file's own verdict).
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir

import contact_law  # noqa: E402
import numpy as np  # noqa: E402
from scene_io import log  # noqa: E402
from yade import O, utils  # noqa: E402


def main(spec_path, out_dir):
    t0 = time.time()
    with open(spec_path) as fh:
        spec = json.load(fh)
    m = spec["material"]
    with np.load(spec["bed_file"], allow_pickle=False) as d:
        bed = {k: d[k] for k in ("x", "z", "r", "vx", "vz", "spin")}
        meta = json.loads(str(d["meta_json"]))
    law = contact_law.law_of(spec)
    mats = contact_law.Materials(law, m["r_min"], m["r_max"], spec["n_size_classes"])
    walls = meta["walls"]
    for pos, axis in (((0, 0, walls["floor"]), 2), ((walls["rear"], 0, 0), 0),
                      ((walls["front"], 0, 0), 0)):
        O.bodies.append(utils.wall(pos, axis=axis, material=mats.other))
    for x, z, r, vx, vz, w in zip(bed["x"], bed["z"], bed["r"], bed["vx"], bed["vz"],
                                  bed["spin"], strict=True):
        b = utils.sphere((float(x), 0.0, float(z)), float(r), material=mats.for_radius(float(r)))
        b.state.blockedDOFs = "yXZ"
        b.state.vel = (float(vx), 0.0, float(vz))
        b.state.angVel = (0.0, float(w), 0.0)
        O.bodies.append(b)
    contact_law.install(law, gravity=spec["g"], dt=spec["dt"], fixer_period=1)
    os.makedirs(out_dir, exist_ok=True)
    tmp = os.path.join(out_dir, "bed.tmp.yade.gz")
    O.save(tmp)
    os.replace(tmp, os.path.join(out_dir, "bed.yade.gz"))
    info = {"spec": spec, "n_grains": int(len(bed["x"])), "imported_from": meta,
            "settled": bool(meta.get("settled", True)), "wall_time_s": time.time() - t0}
    with open(os.path.join(out_dir, "bed.json.tmp"), "w") as fh:
        json.dump(info, fh, indent=1)
    os.replace(os.path.join(out_dir, "bed.json.tmp"), os.path.join(out_dir, "bed.json"))
    log({"event": "done", "n_grains": info["n_grains"], "settled": info["settled"]})


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
