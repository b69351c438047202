"""Figures of a diagnosis folder (docs/diagnosis.md): the where-table as a heat map (channel x phase,
RMSD over the channel's range) and every candidate's predicted against re-solved objective decrease.

    python -m sprintsim.diagnosis_figures DIR  # DIR/where_heatmap.png, candidates.png, before_after.png, probe_wrench.png
"""
import json
import math
import os
import sys

PHASES = ["flight_before", "impact", "mid_stance", "push_off", "flight_after"]
PHASE_LABELS = ["flight\nbefore", "impact\n(30 ms)", "mid-\nstance", "push-\noff", "flight\nafter"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def where_heatmap(where, path, rows=30):
    """The `rows` channels with the largest relative RMSD in any phase, phases as columns."""
    plt = _pyplot()
    import numpy as np

    worst = {}
    for c in where:
        worst[c["channel"]] = max(worst.get(c["channel"], 0.0), c["relative"] if c["relative"] is not None else 0.0)
    channels = sorted(worst, key=lambda ch: -worst[ch])[:rows]
    grid = np.full((len(channels), len(PHASES)), np.nan)
    for c in where:
        if c["channel"] in channels and c["relative"] is not None:
            grid[channels.index(c["channel"]), PHASES.index(c["phase"])] = c["relative"]
    fig, ax = plt.subplots(figsize=(6.0, 0.8 + 0.25 * len(channels)))
    im = ax.imshow(grid, aspect="auto", cmap="magma_r", vmin=0, vmax=max(1e-9, float(np.nanmax(grid))))
    ax.set_xticks(range(len(PHASES)), PHASE_LABELS, fontsize=8)
    ax.set_yticks(range(len(channels)), channels, fontsize=7)
    ax.set_title("Where the simulation misses the data\n(RMSD over the channel's range, mesh points)", fontsize=9)
    fig.colorbar(im, ax=ax, shrink=0.6, label="relative RMSD")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def candidates_figure(candidates, threshold, path):
    """Predicted (from the KKT point) and re-solved (in the basin found) objective decrease."""
    plt = _pyplot()
    names = [c["effect"] + "." + c["parameter"] for c in candidates]
    pred = [c.get("predicted_decrease") or 0.0 for c in candidates]
    res = [c.get("objective_decrease") if c.get("resolved") and c.get("objective_decrease") is not None else math.nan
           for c in candidates]
    fig, ax = plt.subplots(figsize=(7.0, 0.9 + 0.35 * len(names)))
    y = range(len(names))
    ax.barh([k - 0.2 for k in y], pred, height=0.4, color="#999999", label="predicted (KKT point)")
    ax.barh([k + 0.2 for k in y], [0 if math.isnan(r) else r for r in res], height=0.4, color="#c8102e",
            label="re-solved (within its basin)")
    for k, c in enumerate(candidates):
        if c.get("accepted"):
            ax.text(0, k + 0.2, " accepted", va="center", fontsize=7, color="white")
    ax.axvline(threshold, color="black", lw=0.8, ls="--", label="null threshold")
    ax.set_yticks(list(y), names, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("objective decrease")
    ax.set_xscale("symlog", linthresh=max(threshold * 1e-2, 1e-9))
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Which effect", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _read_sto(path):
    """(column names, rows) of an OpenSim .sto/.mot table."""
    with open(path) as f:
        lines = f.read().splitlines()
    start = next(k for k, line in enumerate(lines) if line.strip() == "endheader") + 1
    names = lines[start].split("\t")
    rows = [[float(v) for v in line.split("\t")] for line in lines[start + 1:] if line.strip()]
    return names, rows


def probe_figure(folder, events, path):
    """The free-wrench probe's pelvis residuals over time (forces and moments), the stance shaded."""
    import glob

    files = sorted(glob.glob(os.path.join(folder, "probe", "*_actuators.sto")))
    if not files:
        return False
    names, rows = _read_sto(files[0])
    t = [r[0] for r in rows]
    plt = _pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(6.5, 5.0), sharex=True)
    for k, name in enumerate(names):
        if not (name.startswith("pelvis_") and name.endswith("_reserve")):
            continue
        coord = name[: -len("_reserve")]
        ax = axes[0] if coord in ("pelvis_tx", "pelvis_ty", "pelvis_tz") else axes[1]
        ax.plot(t, [r[k] for r in rows], marker="o", ms=3, lw=1.2, label=coord)
    for ax, unit in zip(axes, ("force [N]", "moment [N m]")):
        if events and events.get("touchdown") is not None:
            ax.axvspan(events["touchdown"], events["takeoff"], color="#dddddd", zorder=0, label="stance")
        ax.axhline(0, color="black", lw=0.6)
        ax.set_ylabel(unit)
        ax.legend(fontsize=7, ncol=2)
    axes[0].set_title("Free-wrench probe: what the data demand at the pelvis beyond the model", fontsize=9)
    axes[1].set_xlabel("time [s] (mesh points)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return True


def _series(folder, kind):
    """{channel: (times, values)} of a run folder's simulated (kind "") or tracked ("_experimental")
    or measured ("_measured") kinematics [deg, m] and GRF forces [N]."""
    import glob

    out = {}
    for stem, prefix in (("_kinematics", "q."), ("_grf", "grf.")):
        files = [f for f in glob.glob(os.path.join(folder, "*" + stem + kind + ".mot"))]
        if not files:
            continue
        names, rows = _read_sto(files[0])
        t = [r[0] for r in rows]
        for k, n in enumerate(names[1:], start=1):
            if stem == "_grf" and not n.endswith(("_vx", "_vy", "_vz")):
                continue
            label = prefix + ("f" + n[-1] if stem == "_grf" else n)
            out[label] = (t, [r[k] for r in rows])
    return out


def before_after_figure(folder, diag, path, channels=4):
    """The candidate that gained most (an accepted one first): its re-solve against the reference
    and the data, for the channels whose RMSD over the data's range changed most."""
    cands = [c for c in diag.get("candidates", []) if c.get("resolved") and c.get("folder")]
    if not cands:
        return False
    c = max(cands, key=lambda c: (bool(c.get("accepted")), c.get("objective_decrease") or 0.0))
    ref_folder = (diag.get("reference") or {}).get("folder", "")
    ref_dir = ref_folder if os.path.isdir(ref_folder) else os.path.join(folder, "resolves", "null")
    cand_dir = c["folder"] if os.path.isdir(c["folder"]) else os.path.join(folder, "resolves", os.path.basename(c["folder"]))
    ref, with_, exp = _series(ref_dir, ""), _series(cand_dir, ""), _series(ref_dir, "_experimental")
    measured = _series(ref_dir, "_measured")
    change = []
    for ch, (t, e) in exp.items():
        if ch not in ref or ch not in with_ or len(ref[ch][1]) != len(e) or len(with_[ch][1]) != len(e):
            continue
        span = max(e) - min(e)
        if span <= 0:
            continue
        rms = lambda s: math.sqrt(sum((a - b) ** 2 for a, b in zip(s, e)) / len(e))  # noqa: E731
        change.append((abs(rms(ref[ch][1]) - rms(with_[ch][1])) / span, ch))
    if not change:
        return False
    top = [ch for _, ch in sorted(change, reverse=True)[:channels]]
    plt = _pyplot()
    fig, axes = plt.subplots(len(top), 1, figsize=(6.5, 1.9 * len(top) + 0.6), sharex=True, squeeze=False)
    events = diag.get("events") or {}
    for ax, ch in zip(axes[:, 0], top):
        if ch in measured:
            ax.plot(*measured[ch], color="black", lw=0.8, label="data (own rate)")
        ax.plot(*exp[ch], "k.", ms=4, label="data at the mesh points")
        ax.plot(*ref[ch], color="#888888", marker="o", ms=3, lw=1.0, label="reference (null value)")
        ax.plot(*with_[ch], color="#c8102e", marker="o", ms=3, lw=1.2, label=f"with {c['effect']}.{c['parameter']}")
        if events.get("touchdown") is not None:
            ax.axvspan(events["touchdown"], events["takeoff"], color="#eeeeee", zorder=0)
        ax.set_ylabel(ch + (" [N]" if ch.startswith("grf.") else ""), fontsize=8)
    axes[0, 0].legend(fontsize=7, ncol=2)
    axes[0, 0].set_title(f"Before and after: {c['effect']}.{c['parameter']} at {c.get('estimate'):.4g} "
                         f"{c.get('unit', '')} (stance shaded)", fontsize=9)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return True


def main(argv):
    if len(argv) != 2:
        print("usage: python -m sprintsim.diagnosis_figures DIR", file=sys.stderr)
        return 2
    folder = argv[1]
    path = os.path.join(folder, "diagnosis.json")
    try:
        with open(path) as f:
            d = json.load(f)
    except (OSError, ValueError) as e:
        print(f"diagnosis_figures: error: {path}: {e}", file=sys.stderr)
        return 2
    if d.get("where"):
        where_heatmap(d["where"], os.path.join(folder, "where_heatmap.png"))
    if d.get("candidates"):
        candidates_figure(d["candidates"], d.get("null_threshold", {}).get("objective", 0.0),
                          os.path.join(folder, "candidates.png"))
    before_after_figure(folder, d, os.path.join(folder, "before_after.png"))
    if d.get("probe", {}).get("converged"):
        probe_figure(folder, d.get("events"), os.path.join(folder, "probe_wrench.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
