"""The result schema every engine's scene scripts write and the host reads.

A scene's input carries the names of the series it is to record (``series``), in this
order, and its ``result.npz`` holds each (a bar wheel's as ``series_<name>`` beside its
snapshots, a plate's as ``<name>``); the assembler and the xi fit read them by the same
names, with the units given here.  The scripts run in the engines' own
interpreters and cannot import the host package, so the schema travels with the input, as the
scaled contact law does.
"""
from __future__ import annotations

#: The bar wheel's samples (``bar_wheel.py`` of every engine), name -> units: time since the
#: start, hub position, the bar's unwrapped rotation, hub x-velocity (instantaneous and
#: averaged over the sample interval), the grains' torque on the bar about +y (averaged), the
#: motor power P = -omega T_y, the bar's measured angular velocity, and YADE's torque check
#: (its relative error; 0 where the engine does not compute one).
WHEEL_SERIES = {"t": "s", "x": "m", "z": "m", "angle": "rad", "V": "m s-1", "V_mean": "m s-1",
                "T_y": "N m", "P": "W", "omega_y": "rad s-1", "torque_check": "1"}

#: What every bar wheel's ``result.npz`` says of its run in ``meta_json`` (the assembler reads
#: them): why it stopped, the grains it removed and holds at the end, its steps and their
#: size [s], its wall time [s], the hub's height at t = 0 [m] and whether it was resumed.
WHEEL_META = ("stop_reason", "removed_grains", "n_grains_end", "iterations", "dt",
              "wall_time_s", "z0", "resumed")

#: The xi plate's samples (``xi_calibration.py`` in YADE, ``xi_plate.py`` in LAMMPS), name ->
#: units: time since the plate started, its height, its depth below the free surface, and the
#: grains' vertical and horizontal force on it (averaged over the sample interval).
PLATE_SERIES = {"t": "s", "z_plate": "m", "depth": "m", "F_z": "N", "F_x": "N"}

