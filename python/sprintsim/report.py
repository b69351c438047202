"""The report of a run folder: Markdown with PNG figures like the seed paper's (experimental versus
simulated coordinates, GRF and joint moments over the window with touchdown and take-off marked,
activations, the contact sphere layout), plus the RMSD table.

    python -m sprintsim.report RUN_FOLDER [--output RUN_FOLDER/report]
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ET

from . import read_run

_GROUPS = [
    ("pelvis", ["pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz"]),
    ("right_leg", ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r",
                   "subtalar_angle_r", "mtp_angle_r"]),
    ("left_leg", ["hip_flexion_l", "hip_adduction_l", "hip_rotation_l", "knee_angle_l", "ankle_angle_l",
                  "subtalar_angle_l", "mtp_angle_l"]),
    ("trunk_arms", ["lumbar_extension", "lumbar_bending", "lumbar_rotation", "arm_flex_r", "arm_add_r",
                    "arm_rot_r", "elbow_flex_r", "arm_flex_l", "arm_add_l", "arm_rot_l", "elbow_flex_l"]),
]


def _grid(n):
    cols = min(4, n)
    rows = (n + cols - 1) // cols
    return rows, cols


def _mark_stance(ax, trial):
    ax.axvspan(trial["touchdown_s"], trial["takeoff_s"], color="0.9", zorder=0)


def _panels(n, height):
    """A grid of n panels (at most 4 per row), each 3.2 x `height` inches."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, cols = _grid(n)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, height * rows), squeeze=False)
    return fig, axes


def _save(fig, axes, n, title, path, fontsize=10, xlabel=True):
    """Blank the unused panels, title the figure, write it as PNG and close it; returns path."""
    import matplotlib.pyplot as plt

    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(title, fontsize=fontsize)
    if xlabel:
        fig.supxlabel("time [s]", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _compare(run, trial, kind, columns, title, ylabel, path, scale=1.0):
    sim = run.table(trial, kind)
    exp = run.table(trial, kind + "_experimental")
    columns = [c for c in columns if c in sim.columns]
    if not columns:
        return None
    fig, axes = _panels(len(columns), 2.4)
    info = run.summary["trials"][trial]
    for ax, c in zip(axes.flat, columns):
        _mark_stance(ax, info)
        ax.plot(exp.index, exp[c] * scale, color="k", lw=1.5, label="experimental")
        ax.plot(sim.index, sim[c] * scale, color="tab:red", lw=1.5, ls="--", label="simulated")
        ax.set_title(c, fontsize=9)
        ax.tick_params(labelsize=7)
    axes.flat[0].legend(fontsize=7)
    return _save(fig, axes, len(columns), f"{title} ({ylabel}); grey: stance", path)


def _activations(run, trial, path):
    try:
        act = run.table(trial, "activations")
    except (OSError, ValueError, RuntimeError):
        return None
    side = [c for c in act.columns if c.endswith("_r")] or list(act.columns)
    top = sorted(side, key=lambda c: -act[c].max())[:12]
    fig, axes = _panels(len(top), 2.2)
    info = run.summary["trials"][trial]
    for ax, c in zip(axes.flat, top):
        _mark_stance(ax, info)
        ax.plot(act.index, act[c], color="tab:blue")
        ax.set_ylim(0, 1.05)
        ax.set_title(c, fontsize=9)
        ax.tick_params(labelsize=7)
    return _save(fig, axes, len(top), "Simulated activations (the 12 most active stance-side MTUs); grey: stance", path,
                 xlabel=False)


def _emg(run, trial, path):
    """EMG envelopes (normalised) against the mean activation of the MTUs each channel maps to."""
    cmp = run.emg(trial)
    if cmp.empty:
        return None
    env = run.table(trial, "emg")
    act = run.table(trial, "activations")
    fig, axes = _panels(len(cmp), 2.3)
    info = run.summary["trials"][trial]
    for ax, (_, r) in zip(axes.flat, cmp.iterrows()):
        _mark_stance(ax, info)
        a = act[r["muscles"]].mean(axis=1)
        ax.plot(env.index, env[r["channel"]], color="k", lw=1.5, label="EMG envelope")
        ax.plot(a.index, a, color="tab:blue", lw=1.5, ls="--", label="activation")
        cor = r["correlation"]
        title = f"{r['channel']} vs {', '.join(r['muscles'])}"
        ax.set_title(title if len(title) < 40 else title[:37] + "...", fontsize=8)
        ax.text(0.02, 0.9, f"r = {cor:.2f}" if cor is not None and cor == cor else "r = -", transform=ax.transAxes,
                fontsize=7)
        ax.set_ylim(0, 1.05)
        ax.tick_params(labelsize=7)
    axes.flat[0].legend(fontsize=7, loc="upper right")
    return _save(fig, axes, len(cmp), "EMG envelopes (normalised to their maxima) vs simulated activations (mean of "
                 "the mapped MTUs); grey: stance", path, fontsize=9)


def _layout(run, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = os.path.join(run.folder, "contact_layout.xml")
    if not os.path.exists(f):
        return None
    root = ET.parse(f).getroot()
    fig, ax = plt.subplots(figsize=(5, 3))
    for s in root.iter("Sphere"):
        loc = [float(v) for v in (s.findtext("location") or "0 0 0").split()]
        body = s.findtext("body") or s.get("body") or ""
        ax.scatter(loc[0], loc[2], s=80, color="tab:orange" if "toe" in body else "tab:green")
        ax.annotate(f"{s.get('name')} ({body})", (loc[0], loc[2]), fontsize=7, xytext=(4, 4), textcoords="offset points")
    ax.set_xlabel("x in the segment frame [m] (anterior)")
    ax.set_ylabel("z [m] (lateral)")
    ax.set_title("Contact sphere centres (green: rearfoot, orange: forefoot)", fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def make_report(folder, output=None):
    """Writes report.md and PNG figures into `output` (default FOLDER/report); returns the .md path."""
    run = read_run(folder)
    out = output or os.path.join(run.folder, "report")
    os.makedirs(out, exist_ok=True)
    s = run.summary
    lines = [f"# sprintsim run: {os.path.basename(os.path.abspath(run.folder))}", "",
             f"- {'converged' if s['converged'] else '**NOT CONVERGED**'} ({s['status']}), {s['iterations']} iterations, "
             f"{s['wall_seconds']:.1f} s; objective {s['objective']:.4g}",
             f"- largest pelvis residual {s['max_pelvis_residual_bw']:.2e} BW", ""]
    for trial in run.trials:
        info = s["trials"][trial]
        lines += [f"## {trial}", "",
                  f"Window {info['window_s'][0]:.3f}–{info['window_s'][1]:.3f} s, stance {info['touchdown_s']:.3f}–"
                  f"{info['takeoff_s']:.3f} s (grey in the figures).", "", "| category | RMSD |", "|---|---|"]
        for k, v in info["categories"].items():
            lines.append(f"| {k} | {v:.3g} |")
        lines.append("")
        figs = []
        for name, cols in _GROUPS:
            figs.append(_compare(run, trial, "kinematics", cols, f"{trial}: {name.replace('_', ' ')} coordinates",
                                 "degrees; pelvis translations cm", os.path.join(out, f"{trial}_{name}.png")))
        grf_cols = [c for c in run.table(trial, "grf").columns if "_force_" in c and c[-2] == "v"]
        figs.append(_compare(run, trial, "grf", grf_cols, f"{trial}: ground reaction force", "N",
                             os.path.join(out, f"{trial}_grf.png")))
        mom = [c for c in run.table(trial, "moments").columns
               if not c.startswith("pelvis") and "mtp" not in c and c.endswith("_moment")][:12]
        figs.append(_compare(run, trial, "moments", mom, f"{trial}: joint moments", "N m",
                             os.path.join(out, f"{trial}_moments.png")))
        figs.append(_activations(run, trial, os.path.join(out, f"{trial}_activations.png")))
        figs.append(_emg(run, trial, os.path.join(out, f"{trial}_emg.png")))
        for f in figs:
            if f:
                lines += [f"![{os.path.basename(f)}]({os.path.basename(f)})", ""]
        cmp = run.emg(trial)
        if not cmp.empty:
            lines += ["| EMG channel | MTUs (mean activation) | correlation r |", "|---|---|---|"]
            for _, r in cmp.iterrows():
                c = r["correlation"]
                lines.append(f"| {r['channel']} | {', '.join(r['muscles'])} | {'–' if c is None or c != c else f'{c:.2f}'} |")
            lines.append("")
        lines += ["| variable | RMSD |", "|---|---|"]
        for _, row in run.rmsd(trial).iterrows():
            v = row["rmsd"]
            lines.append(f"| {row['variable']} | {'–' if v is None or v != v else f'{v:.3g}'} |")
        lines.append("")
    lay = _layout(run, os.path.join(out, "contact_layout.png"))
    if lay:
        lines += ["## Contact model", "", f"![contact layout]({os.path.basename(lay)})", ""]
        for k, v in s.get("parameters", {}).items():
            lines.append(f"- {k} = {v:.6g}")
    md = os.path.join(out, "report.md")
    tmp = md + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, md)
    return md


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m sprintsim.report", description=__doc__.split("\n\n")[0])
    p.add_argument("run", help="run folder written by track_sprint track/calibrate/validate")
    p.add_argument("--output", help="report folder (default RUN/report)")
    a = p.parse_args(argv)
    if not os.path.exists(os.path.join(a.run, "summary.json")):
        print(f"sprintsim.report: error: {a.run} is not a run folder (no summary.json)", file=sys.stderr)
        return 2
    print(make_report(a.run, a.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
