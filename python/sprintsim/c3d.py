"""Import a raw .c3d (markers, force plates, EMG) into the files sprintsim and
OpenSim read: a .trc (metres written as mm, OpenSim axes), a GRF .mot with the
force plates combined per foot (force, centre of pressure, free moment) and an
ExternalLoads .xml for it, and an EMG CSV of the analog channels that are not
force-plate channels.

Axes: OpenSim Y is the lab's vertical (the c3d POINT:Y_SCREEN axis, +Z by
default); OpenSim X is the horizontal lab axis along which the markers travel
most (the running direction); Z = X × Y. Pass ``rotation`` (3×3, lab → OpenSim)
to override. Plates are assigned to the foot whose heel/toe markers are nearest
to the plate's centre of pressure during its loaded interval.
"""
from __future__ import annotations

import pathlib

import numpy as np

AXES = {"+X": np.array([1.0, 0, 0]), "-X": np.array([-1.0, 0, 0]), "+Y": np.array([0, 1.0, 0]),
        "-Y": np.array([0, -1.0, 0]), "+Z": np.array([0, 0, 1.0]), "-Z": np.array([0, 0, -1.0])}


class C3dError(ValueError):
    pass


def _param(c, group, name, default=None):
    try:
        return c["parameters"][group][name]["value"]
    except KeyError:
        return default


def lab_to_opensim(c, points=None):
    """The rotation (3×3) taking lab vectors to OpenSim axes (see module doc)."""
    up_name = _param(c, "POINT", "Y_SCREEN", ["+Z"])
    up_name = up_name[0] if len(up_name) else "+Z"
    if up_name not in AXES:
        raise C3dError(f"POINT:Y_SCREEN is {up_name!r}, expected one of {sorted(AXES)}")
    up = AXES[up_name]
    pts = c["data"]["points"][:3] if points is None else points
    centroid = np.nanmean(pts, axis=1)  # 3 × frames
    valid = np.all(np.isfinite(centroid), axis=0)
    if valid.sum() < 2:
        raise C3dError("not enough marker frames to find the running direction")
    travel = centroid[:, valid][:, -1] - centroid[:, valid][:, 0]
    travel = travel - travel.dot(up) * up
    k = int(np.argmax(np.abs(travel)))
    forward = np.zeros(3)
    forward[k] = np.sign(travel[k])
    z = np.cross(forward, up)
    return np.vstack([forward, up, z])


def _foot_of_plate(cop_lab, loaded, labels, pts):
    """'r' or 'l': the side whose foot markers are nearest to the mean COP."""
    mean_cop = np.nanmean(cop_lab[:, loaded], axis=1)
    best = None
    for side, prefix in (("r", "R"), ("l", "L")):
        idx = [i for i, n in enumerate(labels) if n.upper().startswith(prefix) and
               any(k in n.upper() for k in ("HEE", "TOE", "MT", "CAL"))]
        if not idx:
            continue
        d = np.nanmean(np.linalg.norm(pts[:3, idx][:, :, loaded].mean(axis=1) - mean_cop[:, None], axis=0)) \
            if pts.shape[2] == loaded.size else np.nan
        if best is None or d < best[1]:
            best = (side, d)
    if best is None:
        raise C3dError("no heel/toe markers (names starting with R or L and containing HEE, TOE, MT or CAL) "
                       "to assign force plates to feet")
    return best[0]


def read_c3d(path, threshold=20.0, rotation=None):
    """Markers, per-foot GRF and EMG of a .c3d, in OpenSim axes and SI units.
    Returns a dict with 'markers' (names, rate, time, xyz[frames, markers, 3] in m),
    'grf' (rate, time, per-foot arrays) and 'emg' (rate, time, names, data)."""
    import ezc3d

    path = pathlib.Path(path)
    if not path.is_file():
        raise C3dError(f"{path}: cannot open the .c3d file")
    c = ezc3d.c3d(str(path), extract_forceplat_data=True)
    labels = list(_param(c, "POINT", "LABELS", []))
    units = _param(c, "POINT", "UNITS", ["mm"])
    scale = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}.get(units[0] if len(units) else "mm")
    if scale is None:
        raise C3dError(f"{path}: POINT:UNITS is {units[0]!r}, expected mm, cm or m")
    rate = float(_param(c, "POINT", "RATE")[0])
    arate = float(_param(c, "ANALOG", "RATE")[0])
    pts = np.array(c["data"]["points"][:3], dtype=float)  # 3 × markers × frames, lab units
    pts[pts == 0] = np.nan  # c3d gaps are zeros
    R = lab_to_opensim(c, pts) if rotation is None else np.asarray(rotation, dtype=float)
    keep = [i for i, n in enumerate(labels) if n and not n.startswith("*")]
    xyz = np.einsum("ij,jmf->fmi", R, pts[:, keep, :]) * scale
    nf = pts.shape[2]
    markers = {"names": [labels[i] for i in keep], "rate": rate, "time": np.arange(nf) / rate, "xyz": xyz}

    # Force plates → per foot.
    platforms = c["data"]["platform"]
    na = c["data"]["analogs"].shape[2]
    atime = np.arange(na) / arate
    feet = {s: {"force": np.zeros((na, 3)), "cop_weighted": np.zeros((na, 3)), "moment": np.zeros((na, 3)),
                "plates": []} for s in ("r", "l")}
    pts_at_analog = np.empty((3, pts.shape[1], na))
    frame_of_sample = np.minimum((atime * rate).round().astype(int), nf - 1)
    pts_at_analog[:] = pts[:, :, frame_of_sample]
    for p, pf in enumerate(platforms):
        f_lab = np.asarray(pf["force"], dtype=float)
        pos_scale = {"mm": 1e-3, "m": 1.0}.get(pf.get("unit_position", "mm"), 1e-3)
        mom_scale = {"Nmm": 1e-3, "Nm": 1.0}.get(pf.get("unit_moment", "Nmm"), 1e-3)
        cop_lab = np.asarray(pf["center_of_pressure"], dtype=float)
        tz_lab = np.asarray(pf["Tz"], dtype=float)
        f = (R @ f_lab).T
        vertical = f[:, 1]
        loaded = vertical >= threshold
        if not loaded.any():
            continue
        side = _foot_of_plate(cop_lab, loaded, labels, pts_at_analog)
        cop = (R @ cop_lab).T * pos_scale
        tz = (R @ tz_lab).T * mom_scale
        w = np.where(loaded, vertical, 0.0)
        feet[side]["force"] += np.where(loaded[:, None], f, 0.0)
        feet[side]["cop_weighted"] += w[:, None] * np.nan_to_num(cop)
        feet[side]["moment"] += np.where(loaded[:, None], np.nan_to_num(tz), 0.0)
        feet[side]["plates"].append(p + 1)
    grf = {"rate": arate, "time": atime, "threshold": threshold}
    for side, d in feet.items():
        fy = d["force"][:, 1]
        on = fy >= threshold
        cop = np.zeros((na, 3))
        cop[on] = d["cop_weighted"][on] / fy[on, None]
        force = np.where(on[:, None], d["force"], 0.0)
        moment = np.where(on[:, None], d["moment"], 0.0)
        grf[side] = {"force": force, "cop": cop, "moment": moment, "plates": d["plates"]}

    # EMG: analog channels that are not force-plate channels.
    alabels = list(_param(c, "ANALOG", "LABELS", []))
    plate_channels = set()
    ch = _param(c, "FORCE_PLATFORM", "CHANNEL")
    if ch is not None:
        plate_channels = {int(v) - 1 for v in np.asarray(ch).ravel()}
    emg_idx = [i for i in range(len(alabels)) if i not in plate_channels]
    emg = {"rate": arate, "time": atime, "names": [alabels[i] for i in emg_idx],
           "data": np.asarray(c["data"]["analogs"][0][emg_idx, :], dtype=float).T}
    return {"markers": markers, "grf": grf, "emg": emg, "rotation": R}


def write_trc(path, markers):
    xyz = markers["xyz"] * 1000.0
    names, t = markers["names"], markers["time"]
    nf, nm = xyz.shape[0], xyz.shape[1]
    lines = [f"PathFileType\t4\t(X/Y/Z)\t{pathlib.Path(path).name}",
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
             f"{markers['rate']:g}\t{markers['rate']:g}\t{nf}\t{nm}\tmm\t{markers['rate']:g}\t1\t{nf}",
             "Frame#\tTime\t" + "\t".join(n + "\t\t" for n in names),
             "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(nm)), ""]
    for f in range(nf):
        vals = ["" if not np.isfinite(v) else f"{v:.6f}" for v in xyz[f].ravel()]
        lines.append(f"{f + 1}\t{t[f]:.6f}\t" + "\t".join(vals))
    _write(path, "\n".join(lines) + "\n")


def write_grf_mot(path, grf):
    cols, data = [], []
    for side in ("r", "l"):
        g = grf[side]
        for k, a in enumerate("xyz"):
            cols.append(f"ground_force_{side}_v{a}")
            data.append(g["force"][:, k])
        for k, a in enumerate("xyz"):
            cols.append(f"ground_force_{side}_p{a}")
            data.append(g["cop"][:, k])
        for k, a in enumerate("xyz"):
            cols.append(f"ground_torque_{side}_{a}")
            data.append(g["moment"][:, k])
    M = np.column_stack([grf["time"]] + data)
    head = [pathlib.Path(path).name, "version=1", f"nRows={M.shape[0]}", f"nColumns={M.shape[1]}", "inDegrees=no",
            "endheader", "time\t" + "\t".join(cols)]
    body = "\n".join("\t".join(f"{v:.10g}" for v in row) for row in M)
    _write(path, "\n".join(head) + "\n" + body + "\n")


def write_external_loads(path, grf_mot_name, bodies=("calcn_r", "calcn_l")):
    forces = []
    for side, body in zip(("r", "l"), bodies):
        forces.append(f"""      <ExternalForce name="{'Right' if side == 'r' else 'Left'}GRF">
        <applied_to_body>{body}</applied_to_body>
        <force_expressed_in_body>ground</force_expressed_in_body>
        <point_expressed_in_body>ground</point_expressed_in_body>
        <force_identifier>ground_force_{side}_v</force_identifier>
        <point_identifier>ground_force_{side}_p</point_identifier>
        <torque_identifier>ground_torque_{side}_</torque_identifier>
      </ExternalForce>""")
    _write(path, '<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000">\n  <ExternalLoads>\n'
                 "    <objects>\n" + "\n".join(forces) + f"\n    </objects>\n    <datafile>{grf_mot_name}</datafile>\n"
                 "  </ExternalLoads>\n</OpenSimDocument>\n")


def write_emg_csv(path, emg):
    M = np.column_stack([emg["time"], emg["data"]])
    body = "\n".join(",".join(f"{v:.9g}" for v in row) for row in M)
    _write(path, "time," + ",".join(emg["names"]) + "\n" + body + "\n")


def import_c3d(path, out_dir, name=None, threshold=20.0, rotation=None, overwrite=False):
    """Write <name>.trc, <name>_grf.mot, <name>_grf.xml and <name>_emg.csv into
    out_dir (created if needed). Refuses to overwrite existing files unless
    overwrite=True. Returns the paths and the data read."""
    path = pathlib.Path(path)
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    name = name or path.stem
    files = {"trc": out / f"{name}.trc", "grf_mot": out / f"{name}_grf.mot", "grf_xml": out / f"{name}_grf.xml",
             "emg_csv": out / f"{name}_emg.csv"}
    if not overwrite:
        existing = [str(p) for p in files.values() if p.exists()]
        if existing:
            raise C3dError(f"{existing[0]}: exists; pass overwrite=True to replace it")
    d = read_c3d(path, threshold=threshold, rotation=rotation)
    write_trc(files["trc"], d["markers"])
    write_grf_mot(files["grf_mot"], d["grf"])
    write_external_loads(files["grf_xml"], files["grf_mot"].name)
    write_emg_csv(files["emg_csv"], d["emg"])
    return files, d


def grf_delay(t_ref, f_ref, t, f, max_delay=0.03, step=0.0005):
    """The delay d (s, 0..max_delay in steps of `step`) by which the record (t, f) lags the
    reference (t_ref, f_ref): the d minimising the RMS of f(τ + d) − f_ref(τ) over the
    reference's times inside both records (linear interpolation). f, f_ref: one column or
    several (same columns). Returns (delay, rms at it, rms at 0)."""
    t_ref, t = np.asarray(t_ref, float), np.asarray(t, float)
    f_ref = np.asarray(f_ref, float).reshape(len(t_ref), -1)
    f = np.asarray(f, float).reshape(len(t), -1)
    if f.shape[1] != f_ref.shape[1]:
        raise C3dError(f"grf_delay: {f.shape[1]} columns against {f_ref.shape[1]} in the reference")
    if step <= 0 or max_delay < 0:
        raise C3dError(f"grf_delay: step must be > 0 and max_delay >= 0, got step={step}, max_delay={max_delay}")
    delays = np.arange(0.0, max_delay + 0.5 * step, step)
    inside = (t_ref >= t[0]) & (t_ref + max_delay <= t[-1])
    if inside.sum() < 2:
        raise C3dError("grf_delay: the two records do not overlap")
    tr = t_ref[inside]

    def rms(d):
        g = np.column_stack([np.interp(tr + d, t, f[:, k]) for k in range(f.shape[1])])
        return float(np.sqrt(np.mean((g - f_ref[inside]) ** 2)))

    errs = [rms(d) for d in delays]
    k = int(np.argmin(errs))
    return float(delays[k]), errs[k], errs[0]


def main(argv=None):
    import argparse
    import sys

    from . import read_storage

    p = argparse.ArgumentParser(prog="python -m sprintsim.c3d", description="Import a .c3d, or measure a GRF file's delay.")
    sub = p.add_subparsers(dest="command", required=True)
    imp = sub.add_parser("import", help="write .trc, _grf.mot, _grf.xml and _emg.csv of a .c3d")
    imp.add_argument("c3d")
    imp.add_argument("output")
    imp.add_argument("--overwrite", action="store_true")
    dl = sub.add_parser("delay", help="the delay of a GRF .mot behind the raw force plates of a .c3d, per column")
    dl.add_argument("c3d")
    dl.add_argument("grf_mot")
    dl.add_argument("--max-delay", type=float, default=0.03)
    a = p.parse_args(argv)
    try:
        if a.command == "import":
            files, _ = import_c3d(a.c3d, a.output, overwrite=a.overwrite)
            for v in files.values():
                print(v)
            return 0
        grf = read_c3d(a.c3d)["grf"]
        mot = read_storage(a.grf_mot)
        for side in ("r", "l"):
            for k, axis in enumerate("xyz"):
                col = f"ground_force_{side}_v{axis}"
                if col not in mot["labels"]:
                    raise C3dError(f"{a.grf_mot}: no column {col}")
                ref = grf[side]["force"][:, k]
                d, e, e0 = grf_delay(grf["time"], ref, mot["time"], mot["data"][:, mot["labels"].index(col)], a.max_delay)
                print(f"{col}: delay {1000 * d:.1f} ms (RMS difference {e:.1f} N; {e0:.1f} N without)")
        return 0
    except (C3dError, OSError, ValueError) as e:
        print(f"sprintsim.c3d: error: {e}", file=sys.stderr)
        return 2


def _write(path, text):
    path = pathlib.Path(path)
    tmp = path.with_name(path.name + ".tmp-sprintsim")
    tmp.write_text(text)
    tmp.replace(path)


if __name__ == "__main__":
    raise SystemExit(main())
