"""What every YADE scene of this package shares: its JSON progress lines and its grain list.

Imported by the scenes run inside YADE's interpreter (numpy, yade and the standard library only).
"""
import json

import numpy as np
from yade import O, utils


def log(obj):
    """One JSON line on stdout, flushed (the host reads it as the scene's progress)."""
    print(json.dumps(obj), flush=True)


def grains():
    """(ids, x, z, r) arrays of the bed's grains: dynamic spheres that are not clump members.

    Ids are ints; x, z [m] are the centres in the x-z plane of the 2D bed; r [m] the radii.
    """
    out = []
    for b in O.bodies:
        if b is None or b.isClumpMember or b.isClump or not b.dynamic:
            continue
        if not isinstance(b.shape, utils.Sphere):
            continue
        out.append((b.id, b.state.pos[0], b.state.pos[2], b.shape.radius))
    a = np.array(out).reshape(-1, 4)
    return a[:, 0].astype(int), a[:, 1], a[:, 2], a[:, 3]
