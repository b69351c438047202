"""Passive (a = 0) hip and knee moments of one leg's MTUs at given poses, rigid-tendon estimate.

The De Groote 2016 passive force-length curve (docs/theory.md eq. 61) at the fibre length the
exact path gives with the tendon at its slack length; moments r * F. A quick check of how much a
strength scale adds to the passive moments that resist a swing leg (docs/benchmarks.md).
    PYTHONPATH=python:build/python .venv/bin/python examples/passive_moments.py \
        ../shared/data/dorn2012_sprint/model/JA1_SCALED.osim 0.6667 l 85,-84 49,-141
(poses: hip flexion, knee angle in degrees)
"""
import sys

import numpy as np

import sprintsim


def main(path, strength, side, poses):
    model = sprintsim.load_model(path)
    names = model.muscle_names
    params = model.muscle_parameters()
    coords = model.coordinate_names
    hip, knee = coords.index(f"hip_flexion_{side}"), coords.index(f"knee_angle_{side}")
    for pose in poses:
        h, k = (float(x) for x in pose.split(","))
        q = model.default_q()
        q[hip], q[knee] = np.radians(h), np.radians(k)
        g = model.muscle_paths(q)
        total_hip = total_knee = 0.0
        for i, name in enumerate(names):
            if not name.endswith("_" + side):
                continue
            f0, l0, lts, alpha = (params[name][key] for key in
                                  ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length", "pennation_angle"))
            along = g["length"][i] - lts
            if along <= 0:
                continue
            lm = np.hypot(along, l0 * np.sin(alpha))
            fp = (np.exp(4 * (lm / l0 - 1) / 0.6) - 1) / (np.exp(4) - 1)
            force = max(fp, 0.0) * strength * f0 * along / lm
            total_hip += force * g["moment_arms"][i, hip]
            total_knee += force * g["moment_arms"][i, knee]
        print(f"hip flexion {h:6.1f} deg, knee {k:7.1f} deg: passive hip moment {total_hip:7.1f} N m, "
              f"knee {total_knee:7.1f} N m (strength scale {strength})")


if __name__ == "__main__":
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    main(sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4:])
