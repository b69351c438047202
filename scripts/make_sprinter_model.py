#!/usr/bin/env python3
"""Writes data/models/sprintsim_sprinter.osim, the project's own 37-DOF, 92-MTU sprinter.

    .venv/bin/python scripts/make_sprinter_model.py [--output FILE]

Authored by the sprintsim project (not derived from any distributed OpenSim model), from
published figures, scaled to the seed paper's athlete (72.2 kg, 1.79 m):

* segment lengths as fractions of height (Drillis & Contini 1966, as in Winter 2009, Fig. 4.1);
* segment masses, centres of mass and radii of gyration of de Leva (1996, male, Table 4);
* hip joint centre from the inter-ASIS width (Bell, Pedersen & Brand 1990);
* joint axes of the ankle, subtalar and MTP joints after Inman (1976);
* muscle architecture (maximal isometric force, optimal fibre length, pennation) after the
  lower-limb table of Delp et al. (1990), forces scaled by 2.5 (mass / 75 kg)^(2/3) and lengths
  by height / 1.80 m; trunk muscles are the project's estimates;
* muscle paths: origins, via points and insertions placed by the project on its own segment
  frames at the anatomical landmarks named in MUSCLES below (a moving patella point for the
  knee extensors); tendon slack lengths computed here so that the fibre is at its optimal length
  at the median MTU length over sprint poses (needs the built Python module, for the paths).

The output is deterministic: running this again writes the same bytes (docs/sprinter_model.md).
"""
import argparse
import math
import os
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [os.path.join(ROOT, "python"), os.path.join(ROOT, "build", "python")]

MASS, HEIGHT = 72.2, 1.79
S = HEIGHT / 1.80                         # length scale of the path geometry authored at 1.80 m
# Delp et al. (1990) forces are those of an elderly cadaver-based model; ×2.5 (a project choice)
# brings the capacity at strength scale 2 near that of the Hamner-type model the seed paper used
# (docs/sprinter_model.md has both, measured with `track_sprint fit-polynomials --pose`).
STRENGTH = 2.5
FORCE_SCALE = STRENGTH * (MASS / 75.0) ** (2.0 / 3.0)

# Segment lengths [m] (Drillis & Contini fractions of height).
L_THIGH, L_SHANK = 0.245 * HEIGHT, 0.246 * HEIGHT
L_UPPERARM, L_FOREARM, L_HAND = 0.186 * HEIGHT, 0.146 * HEIGHT, 0.108 * HEIGHT
ANKLE_HEIGHT, FOOT_LENGTH = 0.039 * HEIGHT, 0.152 * HEIGHT
SHOULDER_HALF_WIDTH = 0.5 * 0.259 * HEIGHT - 0.04
INTER_ASIS = 0.135 * HEIGHT
HJC = np.array([-0.19, -0.30, 0.36]) * INTER_ASIS   # Bell et al. 1990 (x back, y down, z lateral)
LUMBAR = np.array([-0.095, 0.06, 0.0]) * S          # L5/S1 in the pelvis frame
TRUNK_LENGTH = (0.818 - 0.530) * HEIGHT             # hip to shoulder height (Drillis & Contini)

# de Leva 1996 (male): mass fraction, COM from the proximal end (fraction of length), radii of
# gyration (sagittal, transverse, longitudinal) as fractions of the segment length.
DE_LEVA = {
    "thigh": (0.1416, 0.4095, (0.329, 0.329, 0.149)),
    "shank": (0.0433, 0.4459, (0.255, 0.249, 0.103)),
    "foot": (0.0137, 0.4415, (0.257, 0.245, 0.124)),
    "upperarm": (0.0271, 0.5772, (0.285, 0.269, 0.158)),
    "forearm": (0.0162, 0.4574, (0.276, 0.265, 0.121)),
    "hand": (0.0061, 0.7900, (0.628, 0.513, 0.401)),
    "pelvis": (0.1117, 0.6115, (0.615, 0.551, 0.587)),         # lower trunk (LPT)
    "torso": (0.0694 + 0.1596 + 0.1633, 0.45, (0.33, 0.31, 0.20)),  # head + UPT + MPT
}


def inertia(mass, length, radii):
    """Principal moments [kg m²] about the COM in (x, y, z) body axes, y along the segment."""
    sag, trans, lon = (r * length for r in radii)
    return (mass * trans**2, mass * lon**2, mass * sag**2)


def fmt(v):
    return " ".join(f"{x:.6g}" for x in v)


# --- bodies ---------------------------------------------------------------------------------

def bodies():
    out = []
    m = lambda key: DE_LEVA[key][0] * MASS
    pel_len = 0.18 * S
    out.append(("pelvis", m("pelvis"), (-0.07 * S, 0.02 * S, 0), inertia(m("pelvis"), pel_len, DE_LEVA["pelvis"][2])))
    tor_len = TRUNK_LENGTH + 0.2 * S
    out.append(("torso", m("torso"), (-0.03 * S, 0.32 * S, 0), inertia(m("torso"), tor_len, DE_LEVA["torso"][2])))
    for s in ("r", "l"):
        z = 1 if s == "r" else -1
        out.append((f"femur_{s}", m("thigh"), (0, -DE_LEVA["thigh"][1] * L_THIGH, 0),
                    inertia(m("thigh"), L_THIGH, DE_LEVA["thigh"][2])))
        out.append((f"tibia_{s}", m("shank"), (0, -DE_LEVA["shank"][1] * L_SHANK, 0),
                    inertia(m("shank"), L_SHANK, DE_LEVA["shank"][2])))
        foot = m("foot")
        fi = inertia(foot, FOOT_LENGTH, DE_LEVA["foot"][2])
        # The foot's mass split over talus (8 %), calcaneus + midfoot (75 %) and toes (17 %).
        out.append((f"talus_{s}", 0.08 * foot, (0, 0, 0), tuple(0.02 * v for v in fi)))
        out.append((f"calcn_{s}", 0.75 * foot, (0.10 * S, 0.03 * S, 0), tuple(0.7 * v for v in (fi[1], fi[0], fi[2]))))
        out.append((f"toes_{s}", 0.17 * foot, (0.03 * S, -0.003 * S, -0.01 * S * z), tuple(0.04 * v for v in (fi[1], fi[0], fi[2]))))
        out.append((f"humerus_{s}", m("upperarm"), (0, -DE_LEVA["upperarm"][1] * L_UPPERARM, 0),
                    inertia(m("upperarm"), L_UPPERARM, DE_LEVA["upperarm"][2])))
        out.append((f"ulna_{s}", 0.5 * m("forearm"), (0, -DE_LEVA["forearm"][1] * L_FOREARM, 0),
                    tuple(0.5 * v for v in inertia(m("forearm"), L_FOREARM, DE_LEVA["forearm"][2]))))
        out.append((f"radius_{s}", 0.5 * m("forearm"), (0, -DE_LEVA["forearm"][1] * L_FOREARM, 0),
                    tuple(0.5 * v for v in inertia(m("forearm"), L_FOREARM, DE_LEVA["forearm"][2]))))
        out.append((f"hand_{s}", m("hand"), (0, -0.4 * L_HAND, 0), inertia(m("hand"), L_HAND, DE_LEVA["hand"][2])))
    return out


# --- joints ---------------------------------------------------------------------------------
# (name, parent, child, location in parent, location in child, [(coordinate, axis, range deg, default deg)],
#  translations [(coordinate or None, axis)]) — rotations in order, body-fixed.

def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def mirror_axis(a, side):
    """An axis of the right side; the left side's anatomical twin (reflection z -> -z of a pseudo-vector)."""
    return np.asarray(a, float) if side == "r" else np.array([-a[0], -a[1], a[2]], float)


def mirror_point(p, side):
    return np.asarray(p, float) if side == "r" else np.array([p[0], p[1], -p[2]], float)


def joints():
    J = []
    J.append(("ground_pelvis", "ground", "pelvis", (0, 0, 0), (0, 0, 0),
              [("pelvis_tilt", (0, 0, 1), (-90, 90), 0), ("pelvis_list", (1, 0, 0), (-90, 90), 0),
               ("pelvis_rotation", (0, 1, 0), (-90, 90), 0)],
              [("pelvis_tx", (1, 0, 0), (-5, 50), 0), ("pelvis_ty", (0, 1, 0), (-1, 2), 0.95),
               ("pelvis_tz", (0, 0, 1), (-3, 3), 0)]))
    for s in ("r", "l"):
        ax = lambda a: tuple(mirror_axis(a, s))
        J.append((f"hip_{s}", "pelvis", f"femur_{s}", tuple(mirror_point(HJC, s)), (0, 0, 0),
                  [(f"hip_flexion_{s}", (0, 0, 1), (-40, 120), 0), (f"hip_adduction_{s}", ax((1, 0, 0)), (-30, 30), 0),
                   (f"hip_rotation_{s}", ax((0, 1, 0)), (-40, 40), 0)], []))
        J.append((f"knee_{s}", f"femur_{s}", f"tibia_{s}", (0, -L_THIGH, 0), (0, 0, 0),
                  [(f"knee_angle_{s}", (0, 0, 1), (-150, 10), 0)], []))
        J.append((f"ankle_{s}", f"tibia_{s}", f"talus_{s}", (0, -L_SHANK, 0), (0, 0, 0),
                  [(f"ankle_angle_{s}", ax(unit((-0.105, -0.174, 0.979))), (-50, 40), 0)], []))
        J.append((f"subtalar_{s}", f"talus_{s}", f"calcn_{s}", tuple(mirror_point((-0.035 * S, -0.040 * S, 0.008 * S), s)),
                  tuple(mirror_point((0.040 * S, ANKLE_HEIGHT - 0.040 * S, 0.0), s)),
                  [(f"subtalar_angle_{s}", ax(unit((0.787, 0.605, -0.120))), (-30, 30), 0)], []))
        J.append((f"mtp_{s}", f"calcn_{s}", f"toes_{s}", tuple(mirror_point((0.70 * FOOT_LENGTH, 0.0, 0.001), s)), (0, 0, 0),
                  [(f"mtp_angle_{s}", ax(unit((-0.581, 0.0, 0.814))), (-40, 60), 0)], []))
    J.append(("back", "pelvis", "torso", tuple(LUMBAR), (0, 0, 0),
              [("lumbar_extension", (0, 0, 1), (-90, 45), 0), ("lumbar_bending", (1, 0, 0), (-45, 45), 0),
               ("lumbar_rotation", (0, 1, 0), (-45, 45), 0)], []))
    for s in ("r", "l"):
        ax = lambda a: tuple(mirror_axis(a, s))
        J.append((f"acromial_{s}", "torso", f"humerus_{s}",
                  tuple(mirror_point((0.0, TRUNK_LENGTH - 0.05 * S, SHOULDER_HALF_WIDTH), s)), (0, 0, 0),
                  [(f"arm_flex_{s}", (0, 0, 1), (-90, 90), 0), (f"arm_add_{s}", ax((1, 0, 0)), (-120, 90), 0),
                   (f"arm_rot_{s}", ax((0, 1, 0)), (-90, 90), 0)], []))
        J.append((f"elbow_{s}", f"humerus_{s}", f"ulna_{s}", (0, -L_UPPERARM, 0), (0, 0, 0),
                  [(f"elbow_flex_{s}", ax(unit((0.049, 0.036, 0.998))), (0, 150), 0)], []))
        J.append((f"radioulnar_{s}", f"ulna_{s}", f"radius_{s}", tuple(mirror_point((0.0, 0.0, 0.02 * S), s)), (0, 0, 0),
                  [(f"pro_sup_{s}", ax(unit((-0.018, 0.99, -0.079))), (0, 90), 0)], []))
        J.append((f"radius_hand_{s}", f"radius_{s}", f"hand_{s}", tuple(mirror_point((0.0, -L_FOREARM, 0.0), s)), (0, 0, 0),
                  [(f"wrist_flex_{s}", (0, 0, 1), (-70, 70), 0), (f"wrist_dev_{s}", ax((1, 0, 0)), (-25, 35), 0)], []))
    return J


# --- muscles --------------------------------------------------------------------------------
# Landmarks in segment frames, right side (+z lateral), authored at 1.80 m (scaled by S).
# Pelvis frame: origin mid-ASIS, x anterior, y superior. Femur/tibia: origin at the proximal
# joint centre, y along the shaft. Calcn: origin under the heel on the sole. Toes: at the MTP joint.
K = L_THIGH / S        # knee in the femur frame, at 1.80 m
A = L_SHANK / S        # ankle in the tibia frame
PAT = "PATELLA"        # marker of the moving patella point (femur frame, a function of knee angle)

# (name, Delp 1990 F_max [N], l_opt [m], pennation [deg], path [(body, (x, y, z))])
MUSCLES = [
    ("glut_med1", 546, 0.0535, 8, [("pelvis", (-0.03, 0.03, 0.12)), ("femur", (-0.016, -0.005, 0.058))]),
    ("glut_med2", 382, 0.0845, 0, [("pelvis", (-0.08, 0.05, 0.11)), ("femur", (-0.020, -0.008, 0.060))]),
    ("glut_med3", 435, 0.0646, 19, [("pelvis", (-0.13, 0.02, 0.08)), ("femur", (-0.026, -0.004, 0.056))]),
    ("glut_min1", 180, 0.068, 10, [("pelvis", (-0.03, -0.01, 0.11)), ("femur", (-0.006, -0.003, 0.058))]),
    ("glut_min2", 190, 0.056, 0, [("pelvis", (-0.06, 0.00, 0.11)), ("femur", (-0.010, -0.003, 0.060))]),
    ("glut_min3", 215, 0.038, 1, [("pelvis", (-0.09, -0.02, 0.10)), ("femur", (-0.014, 0.000, 0.056))]),
    ("semimem", 1030, 0.080, 15, [("pelvis", (-0.105, -0.110, 0.070)), ("tibia", (-0.030, -0.045, -0.022))]),
    ("semiten", 328, 0.201, 5, [("pelvis", (-0.110, -0.115, 0.062)), ("tibia", (-0.034, -0.055, -0.020)),
                                ("tibia", (0.010, -0.085, -0.020))]),
    ("bifemlh", 717, 0.109, 0, [("pelvis", (-0.112, -0.108, 0.068)), ("tibia", (-0.028, -0.045, 0.032))]),
    ("bifemsh", 402, 0.173, 23, [("femur", (0.005, -0.21, 0.023)), ("tibia", (-0.028, -0.045, 0.032))]),
    ("sar", 104, 0.579, 0, [("pelvis", (0.00, -0.005, 0.122)), ("femur", (-0.003, -0.37, -0.040)),
                            ("tibia", (-0.030, -0.040, -0.030)), ("tibia", (0.005, -0.080, -0.022))]),
    ("add_long", 418, 0.138, 6, [("pelvis", (-0.005, -0.085, 0.022)), ("femur", (0.005, -0.21, 0.023))]),
    ("add_brev", 286, 0.133, 0, [("pelvis", (-0.020, -0.095, 0.030)), ("femur", (0.004, -0.11, 0.029))]),
    ("add_mag1", 346, 0.087, 5, [("pelvis", (-0.050, -0.110, 0.038)), ("femur", (-0.004, -0.12, 0.026))]),
    ("add_mag2", 312, 0.121, 3, [("pelvis", (-0.085, -0.115, 0.052)), ("femur", (0.005, -0.23, 0.018))]),
    ("add_mag3", 444, 0.131, 5, [("pelvis", (-0.110, -0.118, 0.062)), ("femur", (-0.010, -0.395, -0.028))]),
    ("tfl", 155, 0.095, 3, [("pelvis", (-0.010, 0.005, 0.125)), ("femur", (0.030, -0.09, 0.060)),
                            ("tibia", (0.010, -0.035, 0.038))]),
    ("pect", 177, 0.100, 0, [("pelvis", (-0.010, -0.070, 0.055)), ("femur", (-0.012, -0.060, 0.010))]),
    ("grac", 108, 0.352, 3, [("pelvis", (-0.045, -0.110, 0.020)), ("tibia", (-0.030, -0.040, -0.028)),
                             ("tibia", (0.004, -0.075, -0.020))]),
    ("glut_max1", 382, 0.142, 5, [("pelvis", (-0.130, 0.030, 0.060)), ("pelvis", (-0.135, -0.030, 0.100)),
                                  ("femur", (-0.030, -0.040, 0.040))]),
    ("glut_max2", 546, 0.147, 0, [("pelvis", (-0.150, -0.020, 0.040)), ("pelvis", (-0.145, -0.080, 0.095)),
                                  ("femur", (-0.030, -0.070, 0.035))]),
    ("glut_max3", 368, 0.144, 5, [("pelvis", (-0.165, -0.075, 0.020)), ("pelvis", (-0.125, -0.115, 0.075)),
                                  ("femur", (-0.025, -0.130, 0.030))]),
    ("iliacus", 429, 0.100, 7, [("pelvis", (-0.060, 0.030, 0.085)), ("pelvis", (0.010, -0.065, 0.085)),
                                ("femur", (0.000, -0.035, 0.010)), ("femur", (-0.015, -0.058, 0.008))]),
    ("psoas", 371, 0.104, 8, [("pelvis", (-0.070, 0.080, 0.030)), ("pelvis", (0.008, -0.062, 0.080)),
                              ("femur", (0.000, -0.035, 0.005)), ("femur", (-0.015, -0.060, 0.005))]),
    ("quad_fem", 254, 0.054, 0, [("pelvis", (-0.115, -0.112, 0.072)), ("femur", (-0.032, -0.045, 0.045))]),
    ("gem", 109, 0.024, 0, [("pelvis", (-0.115, -0.070, 0.075)), ("femur", (-0.015, 0.005, 0.045))]),
    ("peri", 296, 0.026, 10, [("pelvis", (-0.150, -0.040, 0.040)), ("pelvis", (-0.100, -0.050, 0.090)),
                              ("femur", (-0.015, 0.008, 0.048))]),
    ("rect_fem", 779, 0.084, 5, [("pelvis", (-0.010, -0.035, 0.100)), ("femur", PAT), ("tibia", (0.040, -0.070, 0.002))]),
    ("vas_med", 1294, 0.089, 5, [("femur", (0.010, -0.20, 0.020)), ("femur", (0.025, -K + 0.10, -0.020)),
                                 ("femur", PAT), ("tibia", (0.040, -0.070, 0.000))]),
    ("vas_int", 1365, 0.087, 3, [("femur", (0.030, -0.19, 0.030)), ("femur", (0.035, -K + 0.11, 0.010)),
                                 ("femur", PAT), ("tibia", (0.040, -0.070, 0.001))]),
    ("vas_lat", 1871, 0.084, 5, [("femur", (0.005, -0.18, 0.035)), ("femur", (0.025, -K + 0.10, 0.030)),
                                 ("femur", PAT), ("tibia", (0.040, -0.070, 0.003))]),
    ("med_gas", 1113, 0.045, 17, [("femur", (-0.020, -K + 0.020, -0.025)), ("tibia", (-0.030, -0.050, -0.020)),
                                  ("calcn", (0.020, 0.032, -0.005))]),
    ("lat_gas", 488, 0.064, 8, [("femur", (-0.020, -K + 0.020, 0.027)), ("tibia", (-0.030, -0.050, 0.022)),
                                ("calcn", (0.020, 0.032, 0.005))]),
    ("soleus", 2839, 0.030, 25, [("tibia", (-0.020, -0.15, 0.007)), ("calcn", (0.020, 0.032, 0.000))]),
    ("tib_post", 1270, 0.031, 12, [("tibia", (-0.010, -0.13, 0.002)), ("tibia", (-0.020, -A + 0.035, -0.020)),
                                   ("calcn", (0.075, 0.035, -0.025)), ("calcn", (0.115, 0.030, -0.030))]),
    ("flex_dig", 310, 0.034, 7, [("tibia", (-0.010, -0.20, -0.010)), ("tibia", (-0.022, -A + 0.030, -0.018)),
                                 ("calcn", (0.070, 0.030, -0.022)), ("calcn", (0.170, -0.005, 0.010)),
                                 ("toes", (0.045, -0.006, 0.012))]),
    ("flex_hal", 322, 0.043, 10, [("tibia", (-0.010, -0.25, 0.020)), ("tibia", (-0.024, -A + 0.028, -0.012)),
                                  ("calcn", (0.072, 0.028, -0.018)), ("calcn", (0.170, -0.005, -0.020)),
                                  ("toes", (0.055, -0.006, -0.022))]),
    ("tib_ant", 603, 0.098, 5, [("tibia", (0.015, -0.16, 0.012)), ("tibia", (0.032, -A + 0.035, -0.008)),
                                ("calcn", (0.125, 0.022, -0.030))]),
    ("per_brev", 348, 0.050, 5, [("tibia", (-0.005, -0.27, 0.030)), ("tibia", (-0.022, -A + 0.030, 0.030)),
                                 ("calcn", (0.060, 0.020, 0.040)), ("calcn", (0.130, 0.012, 0.045))]),
    ("per_long", 754, 0.049, 10, [("tibia", (-0.005, -0.08, 0.035)), ("tibia", (-0.024, -A + 0.028, 0.032)),
                                  ("calcn", (0.062, 0.018, 0.042)), ("calcn", (0.090, 0.008, 0.030)),
                                  ("calcn", (0.130, 0.008, -0.012))]),
    ("per_tert", 90, 0.079, 13, [("tibia", (0.005, -0.32, 0.025)), ("tibia", (0.030, -A + 0.030, 0.018)),
                                 ("calcn", (0.150, 0.030, 0.040))]),
    ("ext_dig", 341, 0.102, 8, [("tibia", (0.008, -0.12, 0.025)), ("tibia", (0.032, -A + 0.035, 0.010)),
                                ("calcn", (0.170, 0.032, 0.012)), ("toes", (0.045, 0.010, 0.012))]),
    ("ext_hal", 108, 0.111, 6, [("tibia", (0.006, -0.20, 0.018)), ("tibia", (0.033, -A + 0.035, -0.004)),
                                ("calcn", (0.170, 0.034, -0.020)), ("toes", (0.055, 0.010, -0.022))]),
]
# Trunk: (name, F_max, l_opt, pennation, path) — the project's estimates.
TRUNK = [
    ("ercspn", 2500, 0.120, 0, [("pelvis", (-0.140, 0.030, 0.030)), ("torso", (-0.070, 0.120, 0.030))]),
    ("intobl", 900, 0.100, 0, [("pelvis", (-0.040, 0.070, 0.110)), ("torso", (0.070, 0.160, -0.015))]),
    ("extobl", 900, 0.120, 0, [("pelvis", (0.000, 0.020, 0.030)), ("torso", (0.030, 0.160, 0.130))]),
]


def patella(side):
    """The knee extensors' patella point in the femur frame against knee angle (radians).

    The patella sits about 5 cm from the knee axis and turns about it by half the knee angle
    (from 33 degrees above the horizontal at full extension), the cartilage's sliding contact.
    """
    angles = np.radians(np.array([-150, -120, -90, -60, -30, 0, 10], float))
    phi = np.radians(33.0) + 0.5 * angles
    r = 0.050 * S
    x = r * np.cos(phi)
    y = -L_THIGH + r * np.sin(phi)
    return angles, x, y


def path_xml(name, side, path):
    pts = []
    z = 1 if side == "r" else -1
    for k, (body, loc) in enumerate(path):
        b = body if body in ("pelvis", "torso") else f"{body}_{side}"
        pname = f"{name}_{side}-P{k + 1}"
        if loc == PAT:
            ang, x, y = patella(side)
            fx = "".join(f"{v:.6g} " for v in ang).strip()
            pts.append(
                f'<MovingPathPoint name="{pname}"><socket_parent_frame>/bodyset/{b}</socket_parent_frame>'
                f'<location>{x[-2]:.6g} {y[-2]:.6g} 0</location>'
                f'<x_location><SimmSpline name="function"><x>{fx}</x><y>{fmt(x)}</y></SimmSpline></x_location>'
                f'<y_location><SimmSpline name="function"><x>{fx}</x><y>{fmt(y)}</y></SimmSpline></y_location>'
                f'<z_location><Constant name="function"><value>{0.002 * z * S:.6g}</value></Constant></z_location>'
                f'<socket_x_coordinate>/jointset/knee_{side}/knee_angle_{side}</socket_x_coordinate>'
                f'<socket_y_coordinate>/jointset/knee_{side}/knee_angle_{side}</socket_y_coordinate>'
                f'<socket_z_coordinate>/jointset/knee_{side}/knee_angle_{side}</socket_z_coordinate>'
                f'</MovingPathPoint>')
        else:
            p = np.asarray(loc, float) * S
            p = mirror_point(p, side)
            pts.append(f'<PathPoint name="{pname}"><socket_parent_frame>/bodyset/{b}</socket_parent_frame>'
                       f'<location>{fmt(p)}</location></PathPoint>')
    return "<GeometryPath name=\"path\"><PathPointSet><objects>" + "".join(pts) + "</objects></PathPointSet></GeometryPath>"


def muscle_xml(name, side, f_max, l_opt, penn, path, slack):
    return (f'<DeGrooteFregly2016Muscle name="{name}_{side}">' + path_xml(name, side, path) +
            f'<max_isometric_force>{f_max * FORCE_SCALE:.6g}</max_isometric_force>'
            f'<optimal_fiber_length>{l_opt:.6g}</optimal_fiber_length>'
            f'<tendon_slack_length>{slack:.6g}</tendon_slack_length>'
            f'<pennation_angle_at_optimal>{math.radians(penn):.6g}</pennation_angle_at_optimal>'
            f'<max_contraction_velocity>10</max_contraction_velocity>'
            f'<tendon_strain_at_one_norm_force>0.049</tendon_strain_at_one_norm_force>'
            f'</DeGrooteFregly2016Muscle>')


def all_muscles():
    out = []
    for s in ("r", "l"):
        for name, f, l, p, path in MUSCLES:
            out.append((name, s, f, l, p, path))
    for s in ("r", "l"):
        for name, f, l, p, path in TRUNK:
            out.append((name, s, f, l, p, path))
    return out


# --- contact, markers -----------------------------------------------------------------------

SPHERES = [  # (name, body, location (right), radius) — the six-sphere layout of the seed paper
    ("s1", "toes", (0.040, -0.010, -0.020)), ("s2", "toes", (0.040, -0.010, 0.030)),
    ("s3", "calcn", (0.030, -0.010, -0.005)), ("s4", "calcn", (0.030, -0.010, 0.030)),
    ("s5", "calcn", (0.130, -0.010, -0.020)), ("s6", "calcn", (0.130, -0.010, 0.040)),
]

MARKERS = [  # (name, body, location (right side; L* mirrored))
    ("ASI", "pelvis", (0.0, 0.0, 0.12)), ("PSI", "pelvis", (-0.15, 0.02, 0.045)),
    ("THI", "femur", (0.01, -0.22, 0.075)), ("KNE", "femur", (0.0, -K + 0.005, 0.05)),
    ("KNM", "femur", (0.0, -K + 0.005, -0.05)), ("TIB", "tibia", (0.01, -0.22, 0.05)),
    ("ANK", "tibia", (-0.005, -A + 0.005, 0.045)), ("ANM", "tibia", (0.005, -A + 0.01, -0.04)),
    ("HEE", "calcn", (-0.01, 0.03, 0.0)), ("MT5", "calcn", (0.17, 0.01, 0.045)),
    ("MT1", "calcn", (0.18, 0.01, -0.035)), ("TOE", "toes", (0.06, 0.015, 0.0)),
    ("SHO", "torso", (0.0, TRUNK_LENGTH / S - 0.03, 0.19)), ("ELB", "humerus", (0.0, -L_UPPERARM / S, 0.04)),
    ("WRI", "radius", (0.0, -L_FOREARM / S, 0.03)),
]


def transform_axis(name, coordinate, axis):
    """A TransformAxis: driven by `coordinate` (identity LinearFunction) or, when None, constant 0."""
    if coordinate is None:
        return (f'<TransformAxis name="{name}"><coordinates /><axis>{fmt(axis)}</axis>'
                f'<Constant name="function"><value>0</value></Constant></TransformAxis>')
    return (f'<TransformAxis name="{name}"><coordinates>{coordinate}</coordinates><axis>{fmt(axis)}</axis>'
            f'<LinearFunction name="function"><coefficients> 1 0</coefficients></LinearFunction></TransformAxis>')


def spare_axes(used):
    """Unit axes completing the used rotation axes to three independent ones (OpenSim needs three)."""
    if len(used) == 3:
        return []
    a1 = used[0]
    if len(used) == 2:
        return [unit(np.cross(a1, used[1]))]
    e = min((np.eye(3)[k] for k in range(3)), key=lambda v: abs(v @ a1))
    a2 = unit(np.cross(a1, e))
    return [a2, unit(np.cross(a1, a2))]


def model_xml(slack, lopt):
    X = ['<?xml version="1.0" encoding="UTF-8" ?>',
         '<!-- sprintsim_sprinter: the sprintsim project\'s own 37-DOF, 92-MTU sprinter (72.2 kg, 1.79 m), '
         'written by scripts/make_sprinter_model.py from published figures; not derived from any distributed model. -->',
         '<OpenSimDocument Version="40000">', '<Model name="sprintsim_sprinter">',
         '<credits>sprintsim project</credits><length_units>meters</length_units><force_units>N</force_units>',
         '<gravity>0 -9.80665 0</gravity>', '<Ground name="ground" />', '<BodySet name="bodyset"><objects>']
    for name, mass, com, I in bodies():
        X.append(f'<Body name="{name}"><mass>{mass:.6g}</mass><mass_center>{fmt(com)}</mass_center>'
                 f'<inertia>{fmt(I)} 0 0 0</inertia></Body>')
    X.append('</objects></BodySet><JointSet name="jointset"><objects>')
    for name, parent, child, lp, lc, rots, trans in joints():
        pf = f"{parent}_offset"
        cf = f"{child}_offset"
        coords = "".join(
            f'<Coordinate name="{c}"><default_value>{math.radians(d):.6g}</default_value>'
            f'<range>{math.radians(r[0]):.6g} {math.radians(r[1]):.6g}</range><clamped>true</clamped>'
            f'<locked>false</locked></Coordinate>' for c, a, r, d in rots)
        coords += "".join(
            f'<Coordinate name="{c}"><default_value>{d:.6g}</default_value><range>{r[0]:.6g} {r[1]:.6g}</range>'
            f'<clamped>true</clamped><locked>false</locked></Coordinate>' for c, a, r, d in trans)
        axes = []
        names = ["rotation1", "rotation2", "rotation3"]
        spare = spare_axes([unit(a) for _, a, _, _ in rots])
        tn = ["translation1", "translation2", "translation3"]
        for k in range(3):
            axes.append(transform_axis(names[k], *((rots[k][0], unit(rots[k][1])) if k < len(rots)
                                                   else (None, spare[k - len(rots)]))))
        for k, default_axis in enumerate(((1, 0, 0), (0, 1, 0), (0, 0, 1))):
            axes.append(transform_axis(tn[k], *((trans[k][0], trans[k][1]) if k < len(trans) else (None, default_axis))))
        X.append(f'<CustomJoint name="{name}"><socket_parent_frame>{pf}</socket_parent_frame>'
                 f'<socket_child_frame>{cf}</socket_child_frame><coordinates>{coords}</coordinates><frames>'
                 f'<PhysicalOffsetFrame name="{pf}"><socket_parent>/{"ground" if parent == "ground" else "bodyset/" + parent}'
                 f'</socket_parent><translation>{fmt(lp)}</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>'
                 f'<PhysicalOffsetFrame name="{cf}"><socket_parent>/bodyset/{child}</socket_parent>'
                 f'<translation>{fmt(lc)}</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames>'
                 f'<SpatialTransform>{"".join(axes)}</SpatialTransform></CustomJoint>')
    X.append('</objects></JointSet>')
    X.append('<ContactGeometrySet><objects><ContactHalfSpace name="floor"><socket_frame>/ground</socket_frame>'
             '<location>0 0 0</location><orientation>0 0 -1.5707963267949</orientation></ContactHalfSpace>')
    for s in ("r", "l"):
        for n, b, loc in SPHERES:
            X.append(f'<ContactSphere name="{n}_{s}"><socket_frame>/bodyset/{b}_{s}</socket_frame>'
                     f'<location>{fmt(mirror_point(loc, s))}</location><orientation>0 0 0</orientation>'
                     f'<radius>0.02</radius></ContactSphere>')
    X.append('</objects></ContactGeometrySet><ForceSet><objects>')
    for s in ("r", "l"):
        for n, _, _ in SPHERES:
            X.append(f'<SmoothSphereHalfSpaceForce name="contact_{n}_{s}"><socket_sphere>/contactgeometryset/{n}_{s}'
                     f'</socket_sphere><socket_half_space>/contactgeometryset/floor</socket_half_space>'
                     f'<stiffness>1000000</stiffness><dissipation>0.5</dissipation><static_friction>0.95</static_friction>'
                     f'<dynamic_friction>0.3</dynamic_friction><viscous_friction>0.3</viscous_friction>'
                     f'<transition_velocity>0.001</transition_velocity><constant_contact_force>1e-05</constant_contact_force>'
                     f'<hertz_smoothing>300</hertz_smoothing><hunt_crossley_smoothing>50</hunt_crossley_smoothing>'
                     f'</SmoothSphereHalfSpaceForce>')
    for (name, s, f, l, p, path) in all_muscles():
        X.append(muscle_xml(name, s, f, lopt[f"{name}_{s}"], p, path, slack[f"{name}_{s}"]))
    X.append('</objects></ForceSet><MarkerSet name="markerset"><objects>')
    for s in ("r", "l"):
        for n, b, loc in MARKERS:
            body = b if b in ("pelvis", "torso") else f"{b}_{s}"
            X.append(f'<Marker name="{s.upper()}{n}"><socket_parent_frame>/bodyset/{body}</socket_parent_frame>'
                     f'<location>{fmt(mirror_point(np.asarray(loc) * S, s))}</location><fixed>false</fixed></Marker>')
    X.append('<Marker name="SACR"><socket_parent_frame>/bodyset/pelvis</socket_parent_frame>'
             f'<location>{fmt(np.array((-0.17, 0.03, 0)) * S)}</location><fixed>false</fixed></Marker>')
    X.append('<Marker name="C7"><socket_parent_frame>/bodyset/torso</socket_parent_frame>'
             f'<location>{fmt((-0.08 * S, TRUNK_LENGTH + 0.04 * S, 0))}</location><fixed>false</fixed></Marker>')
    X.append('</objects></MarkerSet></Model></OpenSimDocument>')
    return "\n".join(X) + "\n"


# Sprint poses over which the tendon slack lengths are set (degrees; also docs/sprinter_model.md).
SPRINT_RANGES = {
    "hip_flexion": (-30, 90), "hip_adduction": (-15, 15), "hip_rotation": (-20, 20), "knee_angle": (-130, 0),
    "ankle_angle": (-35, 30), "subtalar_angle": (-15, 15), "mtp_angle": (-10, 30),
    "lumbar_extension": (-30, 10), "lumbar_bending": (-15, 15), "lumbar_rotation": (-20, 20),
}


def tendon_slack_lengths(xml):
    import sprintsim
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "m.osim")
        with open(path, "w") as f:
            f.write(xml)
        m = sprintsim.load_model(path)
    names = m.coordinate_names
    q0 = np.array(m.default_q())
    rng = np.random.default_rng(20211)
    n = 2000
    Q = np.tile(q0, (n, 1))
    for j, c in enumerate(names):
        key = c[:-2] if c.endswith(("_r", "_l")) else c
        if key in SPRINT_RANGES:
            lo, hi = np.radians(SPRINT_RANGES[key])
            Q[:, j] = rng.uniform(lo, hi, n)
    lengths = np.array([m.muscle_paths(q)["length"] for q in Q])
    slack, lopt = {}, {}
    min_tendon = 0.02 * S
    for i, (name, s, f, l, p, path) in enumerate(all_muscles()):
        key = f"{name}_{s}"
        median = float(np.median(lengths[:, i]))
        cos = math.cos(math.radians(p))
        lopt[key] = l * S
        slack[key] = median - l * S * cos
        if slack[key] < min_tendon:
            # Our path is shorter than the published fibres: keep a 2 cm tendon and shorten the
            # fibres to fit (printed, and listed in docs/sprinter_model.md).
            slack[key] = min_tendon
            lopt[key] = (median - min_tendon) / cos
            print(f"  {key}: optimal fibre length {l * S:.4f} -> {lopt[key]:.4f} m (median path {median:.4f} m)")
    return slack, lopt


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", default=os.path.join(ROOT, "data", "models", "sprintsim_sprinter.osim"))
    a = ap.parse_args()
    placeholder = {f"{n}_{s}": 0.1 for (n, s, *_rest) in all_muscles()}
    slack, lopt = tendon_slack_lengths(model_xml(placeholder, placeholder))
    xml = model_xml(slack, lopt)
    tmp = a.output + ".tmp"
    with open(tmp, "w") as f:
        f.write(xml)
    os.replace(tmp, a.output)
    print(f"wrote {a.output}: {len(bodies())} bodies, {sum(len(j[5]) + len(j[6]) for j in joints())} coordinates, "
          f"{len(all_muscles())} MTUs, {2 * len(SPHERES)} contact spheres")


if __name__ == "__main__":
    main()
