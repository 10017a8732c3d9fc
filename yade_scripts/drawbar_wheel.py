"""The bar wheel pulled back by a constant drawbar force on its hub (Slonaker et al., Eq. 9).

Usage (inside YADE): ``yade -n -x drawbar_wheel.py RUN.json OUT_DIR``

RUN.json is ``bar_wheel.py``'s run plus ``drawbar_force`` [N] (>= 0): a constant force
(-drawbar_force, 0, 0) on the wheel's rigid body, i.e. a pull backward (against +x, the driving
direction) through the hub, held from t = 0 to the end.  Everything else (the scene, the
initial state, the record, checkpoints and resume) is ``bar_wheel.py``'s, run unchanged: this
script only adds the force.  The paper's scaling (Eq. 9) holds F_d / (M g) fixed across a pair.

The force is a YADE permanent force (``O.forces.setPermF``): it survives ForceResetter, so
NewtonIntegrator adds it to the clump's force every step (verified on a free clump: the
velocity after t is -F t / M to 1e-14).  Permanent forces are not saved with the scene, so it
is set again after a checkpoint is loaded: the wheel's recorder is built after every load,
fresh or resumed, and this script's recorder sets the force when it is built.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # the script dir

import bar_wheel  # noqa: E402
from yade import O, utils  # noqa: E402


class DrawbarRecorder(bar_wheel.Recorder):
    """``bar_wheel.Recorder`` that first puts the constant drawbar pull on the wheel."""

    def __init__(self, run, out_dir, cid, members, time0, iter0):
        force = float(run["drawbar_force"])
        if not force >= 0.0:
            raise ValueError(f"drawbar_force = {run['drawbar_force']!r} N must be >= 0 "
                             "(a backward pull; the sign is applied here)")
        super().__init__(run, out_dir, cid, members, time0, iter0)
        O.forces.setPermF(cid, utils.Vector3(-force, 0.0, 0.0))


if __name__ == "__main__":
    # bar_wheel.main builds its recorder by this module-level name; substituting the subclass
    # keeps bar_wheel.py byte-identical (its fingerprint keys every run made without a pull)
    bar_wheel.Recorder = DrawbarRecorder
    bar_wheel.main(sys.argv[1], sys.argv[2])
