import json
import os
import pathlib

import numpy as np
import pytest

import sprintsim

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = pathlib.Path(os.environ.get("SPRINTSIM_DATA", ROOT.parent / "shared" / "data"))
FAL = DATA / "falisse2019_mtu_polynomials"
needs_data = pytest.mark.skipif(not FAL.is_dir(), reason=f"real data not found at {DATA}")


@needs_data
def test_exact_paths_agree_with_the_published_polynomials():
    """Our path lengths and moment arms of subject1.osim at the poses the
    published polynomials were fitted on agree with those polynomials within
    their stated fit error + 1 mm (lengths, RMS per MTU) and their stated
    per-DOF error + 0.5 mm (moment arms)."""
    model = sprintsim.load_model(FAL / "model" / "subject1.osim")
    info = json.load(open(FAL / "derived" / "MuscleInfo_subject1.json"))
    mot = sprintsim.read_storage(FAL / "muscle_analysis_input" / "dummy_motion.mot")
    names = model.coordinate_names
    translations = {"pelvis_tx", "pelvis_ty", "pelvis_tz"}
    poses = mot["data"][::10]  # 500 of the 5000 poses
    lengths, arms = [], []
    for row in poses:
        q = np.zeros(model.nq)
        for j, label in enumerate(mot["labels"]):
            q[names.index(label)] = row[j] if label in translations else np.radians(row[j])  # file is in degrees
        g = model.muscle_paths(q)
        lengths.append(g["length"])
        arms.append(g["moment_arms"])
    lengths, arms = np.array(lengths), np.array(arms)
    muscles = model.muscle_names
    worst_l = worst_r = worst_excess_l = worst_excess_r = 0.0
    for m in info["muscles"]:
        i = muscles.index(m["name"])
        dofs = [names.index(d) for d in m["dofs"]]
        E = np.array(m["exponents"], dtype=float)
        c = np.array(m["coefficients"])
        Q = np.array([[np.radians(r[mot["labels"].index(d)]) for d in m["dofs"]] for r in poses])
        terms = np.prod(Q[:, None, :] ** E[None, :, :], axis=2)
        P = terms @ c
        rms_l = np.sqrt(np.mean((P - lengths[:, i]) ** 2))
        assert rms_l <= m["lMT_error_rms_m"] + 1e-3, m["name"]
        worst_excess_l = max(worst_excess_l, rms_l - m["lMT_error_rms_m"])
        worst_l = max(worst_l, rms_l)
        for k, d in enumerate(dofs):
            # dP/dq_k, exponent k lowered by one
            Ek = E.copy()
            coef = c * Ek[:, k]
            Ek[:, k] = np.maximum(Ek[:, k] - 1, 0)
            dP = np.prod(Q[:, None, :] ** Ek[None, :, :], axis=2) @ coef
            rms_r = np.sqrt(np.mean((-dP - arms[:, i, d]) ** 2))
            stated = float(np.atleast_1d(m["dM_error_rms_m"])[k])
            # The polynomials' own error is stated per DOF; our exact moment arms
            # agree with them to within that error + 0.5 mm (measured: ≤ 0.3 mm).
            assert rms_r <= stated + 0.5e-3, (m["name"], m["dofs"][k], rms_r, stated)
            worst_excess_r = max(worst_excess_r, rms_r - stated)
            worst_r = max(worst_r, rms_r)
    print(f"worst length RMS {1000 * worst_l:.2f} mm ({1000 * worst_excess_l:.2f} mm over the stated fit error), "
          f"worst moment-arm RMS {1000 * worst_r:.2f} mm ({1000 * worst_excess_r:.2f} mm over)")
