"""The figures of a run report, drawn as Haralabidis et al. 2021 (PeerJ) draw theirs (Figs. 3–6):
the processed data as a black line at their own sampling rate, the simulation in colour, the stance
(touchdown to take-off) shaded, one legend per figure, units on every axis.

How a simulated series is drawn says where the problem knows it (docs/theory.md eqs. 100–102):
  collocation  states (q, a) at every collocation point: a line with a marker at each point;
  mesh         moments and reserves, evaluated at the mesh points: markers joined by a thin line;
  held         the GRF, a control held over each mesh interval and matched to the contact model at
               its start: a thin step line with a marker at each interval start.
Each figure function returns a Figure (path, title, caption) or None when the run folder lacks its data.
"""
import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Optional

import pandas as pd

DATA_COLOUR = "black"
SIM_COLOUR = "#d1495b"
STANCE_COLOUR = "0.88"
DPI = 120
STANCE_FORCE_N = 20.0  # the simulated centre of pressure is drawn where F_y >= 20 N (touchdown threshold, eq. 47)
COP_DATA_FRACTION = 0.5  # the data's where F_y >= half its peak: the processed COP is filtered with the force

_STYLE = {"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "xtick.labelsize": 8, "ytick.labelsize": 8,
          "legend.fontsize": 9, "figure.titlesize": 12, "axes.spines.top": False, "axes.spines.right": False}

_NAMES = {"pelvis_tilt": "pelvis tilt", "pelvis_list": "pelvis list", "pelvis_rotation": "pelvis rotation",
          "pelvis_tx": "pelvis x (forward)", "pelvis_ty": "pelvis y (vertical)", "pelvis_tz": "pelvis z (lateral)",
          "mtp_angle": "MTP angle", "lumbar_extension": "lumbar extension", "lumbar_bending": "lumbar bending",
          "lumbar_rotation": "lumbar rotation", "arm_flex": "shoulder flexion", "arm_add": "shoulder adduction",
          "arm_rot": "shoulder rotation", "elbow_flex": "elbow flexion", "pro_sup": "pronation",
          "wrist_flex": "wrist flexion", "wrist_dev": "wrist deviation"}


@dataclass
class Panel:
    """One time plot: `data` and `sim` are Series indexed by time [s] (either may be None)."""
    title: str
    ylabel: str
    data: Optional[pd.Series] = None
    sim: Optional[pd.Series] = None
    style: str = "collocation"
    ylim: Optional[tuple] = None


@dataclass
class Figure:
    """A written figure: the PNG's path, a short title and the caption the report prints under it."""
    path: str
    title: str
    caption: str


def pretty(name):
    """A coordinate or MTU name for a panel title: 'hip_flexion_r' -> 'hip flexion (right)'."""
    side = ""
    if name.endswith("_r") or name.endswith("_l"):
        name, side = name[:-2], " (right)" if name.endswith("_r") else " (left)"
    return _NAMES.get(name, name.replace("_", " ")) + side


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw_sim(ax, sim, style, colour=SIM_COLOUR, label=None):
    t, y = sim.index.to_numpy(dtype=float), sim.to_numpy(dtype=float)
    if style == "collocation":
        ax.plot(t, y, color=colour, lw=1.4, marker="o", ms=3.2, zorder=3, label=label)
    elif style == "mesh":
        ax.plot(t, y, color=colour, lw=0.8, marker="o", ms=4.5, mfc="white", mew=1.3, zorder=3, label=label)
    elif style == "held":
        ax.step(t, y, where="post", color=colour, lw=0.8, zorder=3)
        ax.plot(t[:-1], y[:-1], ls="none", color=colour, marker="o", ms=4.5, mfc="white", mew=1.3, zorder=3,
                label=label)
    else:
        raise ValueError(f"unknown simulation style '{style}'; expected collocation, mesh or held")


def _sim_handle(style, label):
    from matplotlib.lines import Line2D

    if style == "collocation":
        return Line2D([], [], color=SIM_COLOUR, lw=1.4, marker="o", ms=3.2, label=label)
    return Line2D([], [], color=SIM_COLOUR, lw=0.8, marker="o", ms=4.5, mfc="white", mew=1.3, label=label)


def _legend(fig, data_label, sim_label, style, stance):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = []
    if data_label:
        handles.append(Line2D([], [], color=DATA_COLOUR, lw=1.5, label=data_label))
    if sim_label:
        handles.append(_sim_handle(style, sim_label))
    if stance:
        handles.append(Patch(color=STANCE_COLOUR, label=f"stance ({stance[0]:.3f}–{stance[1]:.3f} s)"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), frameon=False)


def time_figure(panels, path, title, stance, data_label, sim_label, style="collocation", ncols=4, size=(2.6, 2.0)):
    """Writes a grid of time plots (None in `panels` leaves a blank cell, to start a row) as PNG;
    returns `path`. `stance` (touchdown, take-off) [s] is shaded in every panel."""
    plt = _pyplot()
    ncols = max(1, min(ncols, len(panels)))
    nrows = math.ceil(len(panels) / ncols)
    used = [i for i, p in enumerate(panels) if p is not None]
    with plt.rc_context(_STYLE):
        fig, axes = plt.subplots(nrows, ncols, figsize=(size[0] * ncols, size[1] * nrows + 0.7), sharex=True,
                                 squeeze=False, layout="constrained")
        flat = list(axes.flat)
        for i, ax in enumerate(flat):
            p = panels[i] if i < len(panels) else None
            if p is None:
                ax.set_visible(False)
                continue
            if stance:
                ax.axvspan(stance[0], stance[1], color=STANCE_COLOUR, lw=0, zorder=0)
            if p.data is not None:
                ax.plot(p.data.index.to_numpy(dtype=float), p.data.to_numpy(dtype=float), color=DATA_COLOUR, lw=1.5,
                        zorder=2)
            if p.sim is not None:
                _draw_sim(ax, p.sim, p.style)
            ax.set_title(p.title)
            ax.set_ylabel(p.ylabel)
            if p.ylim:
                ax.set_ylim(*p.ylim)
            ax.grid(alpha=0.3, lw=0.5)
            ax.margins(x=0)
        for col in range(ncols):
            below = [i for i in used if i % ncols == col]
            if below:
                flat[below[-1]].set_xlabel("time [s]")
                flat[below[-1]].tick_params(labelbottom=True)
        _legend(fig, data_label, sim_label, style, stance)
        fig.suptitle(title, fontweight="bold")
        fig.savefig(path, dpi=DPI)
        plt.close(fig)
    return path


def _unit(coordinate, translations):
    return "position [m]" if coordinate in translations else "angle [deg]"


def _rows(names, ncols):
    """Pads groups of names so each group starts a new row of the grid."""
    out = []
    for group in names:
        out += group + [None] * (-len(group) % ncols)
    while out and out[-1] is None:
        out.pop()
    return out


def coordinates(t, key, title, groups, ncols=4):
    """Coordinates (groups: lists of names, each starting a row) of a trial `t` (report_data.TrialSeries)."""
    from .report_data import TRANSLATIONS

    if t.q_data is None and t.q_sim is None:
        return None
    present = lambda c: (t.q_sim is not None and c in t.q_sim.columns) or (t.q_data is not None and c in t.q_data)
    groups = [[c for c in g if present(c)] for g in groups]
    names = _rows([g for g in groups if g], ncols)
    if not names:
        return None
    panels = [None if c is None else
              Panel(pretty(c), _unit(c, TRANSLATIONS), _column(t.q_data, c), _column(t.q_sim, c), t.q_style)
              for c in names]
    path = os.path.join(t.output, f"{t.trial}_{key}.png")
    time_figure(panels, path, f"{t.trial}: {title}", t.stance, t.data_label("kinematics"), t.sim_label(t.q_style),
                t.q_style, ncols=ncols)
    caption = (f"{title.capitalize()}. Black: the processed motion-capture data ({t.rate_text('kinematics')}); colour: "
               f"the simulation ({t.where(t.q_style)}). Rotations in degrees, translations in m (ground frame: x "
               "forward, y up, z to the right); signs as in the model. Grey: stance.")
    return Figure(path, title, caption)


def _column(df, c):
    return df[c] if df is not None and c in df.columns else None


def grf(t):
    """Ground reaction force [BW], centre of pressure [m] and free moment [N m] of each loaded foot."""
    from .report_data import feet

    if t.grf_data is None and t.grf_sim is None:
        return None
    source = t.grf_data if t.grf_data is not None else t.grf_sim
    bw = t.body_weight_n
    scale, unit = (1.0 / bw, "BW") if bw else (1.0, "N")
    panels = []
    for foot in feet(source):
        loaded = [df for df in (t.grf_data, t.grf_sim)
                  if df is not None and f"ground_force_{foot}_vy" in df and df[f"ground_force_{foot}_vy"].abs().max()
                  >= STANCE_FORCE_N]
        if not loaded:
            continue
        side = {"r": "right", "l": "left"}.get(foot, foot)

        def part(df, column, factor=1.0, floor=None):
            if df is None or column not in df.columns:
                return None
            s = df[column] * factor
            return s if floor is None else s.where(df[f"ground_force_{foot}_vy"] >= floor)

        data_floor = None
        if t.grf_data is not None and f"ground_force_{foot}_vy" in t.grf_data:
            data_floor = max(STANCE_FORCE_N, COP_DATA_FRACTION * t.grf_data[f"ground_force_{foot}_vy"].max())

        for axis, name in (("x", "anterior–posterior"), ("y", "vertical"), ("z", "mediolateral")):
            col = f"ground_force_{foot}_v{axis}"
            panels.append(Panel(f"F{axis} {name} ({side})", f"force [{unit}]", part(t.grf_data, col, scale),
                                part(t.grf_sim, col, scale), "held"))
        for axis, name in (("x", "forward"), ("z", "lateral")):
            col = f"ground_force_{foot}_p{axis}"
            panels.append(Panel(f"COP {axis} ({name}, {side})", "position [m]", part(t.grf_data, col, floor=data_floor),
                                part(t.grf_sim, col, floor=STANCE_FORCE_N), "held"))
        col = f"ground_torque_{foot}_y"
        panels.append(Panel(f"free moment Ty ({side})", "moment [N m]", part(t.grf_data, col),
                            part(t.grf_sim, col), "held"))
    if not panels:
        return None
    path = os.path.join(t.output, f"{t.trial}_grf.png")
    time_figure(panels, path, f"{t.trial}: ground reaction force", t.stance, t.data_label("grf"),
                t.sim_label("held"), "held", ncols=3, size=(3.4, 2.2))
    caption = (f"Ground reaction force{' in body weights (' + f'{bw:.0f} N)' if bw else ' [N]'}, centre of pressure "
               f"in ground (the data's where F_y is at least {COP_DATA_FRACTION:.0%} of its peak — the processed COP is "
               f"filtered with the force, so it ramps in from its flight value at lower loads —, the simulation's "
               f"where F_y ≥ {STANCE_FORCE_N:.0f} N) and free moment. Black: the processed force-plate "
               f"data ({t.rate_text('grf')}); colour: the simulated GRF, a control held constant over each of the "
               f"{t.intervals} mesh intervals (marker at the interval start, where it equals the contact model's "
               "force). Grey: stance.")
    return Figure(path, "ground reaction force", caption)


_LEG_MOMENTS = ["hip_flexion", "hip_adduction", "hip_rotation", "knee_angle", "ankle_angle", "subtalar_angle"]


def moments(t):
    """Lower-limb joint moments [N m]: inverse dynamics of the data against the simulation."""
    if t.moments_data is None and t.moments_sim is None:
        return None
    source = t.moments_sim if t.moments_sim is not None else t.moments_data
    groups = [[f"{j}_{side}_moment" for j in _LEG_MOMENTS if f"{j}_{side}_moment" in source.columns]
              for side in ("r", "l")]
    names = _rows([g for g in groups if g], 3)
    if not names:
        return None
    panels = [None if c is None else
              Panel(pretty(c[:-len("_moment")]).replace(" angle", ""), "moment [N m]", _column(t.moments_data, c), _column(t.moments_sim, c),
                    "mesh") for c in names]
    path = os.path.join(t.output, f"{t.trial}_moments.png")
    time_figure(panels, path, f"{t.trial}: lower-limb joint moments", t.stance, t.data_label("moments"),
                t.sim_label("mesh"), "mesh", ncols=3, size=(3.4, 2.0))
    caption = ("Lower-limb joint moments. Black: inverse dynamics of the processed data "
               f"({t.rate_text('moments')}); colour: the simulated net moment (MTU forces times moment arms plus the "
               f"reserve) at the {t.intervals + 1} mesh points, joined by a thin line. Grey: stance.")
    return Figure(path, "joint moments", caption)


def reserves(t):
    """Reserve actuators at the mesh points, and the peak |reserve| of each coordinate."""
    act = t.actuators
    if act is None:
        return None
    cols = [c for c in act.columns if c.endswith("_reserve")]
    if not cols:
        return None
    plt = _pyplot()
    peak = act[cols].abs().max().sort_values()
    top = list(peak.index[::-1][:6])
    with plt.rc_context(_STYLE):
        fig, (a, b) = plt.subplots(1, 2, figsize=(10.4, max(3.2, 0.22 * len(cols) + 1.2)), layout="constrained",
                                   width_ratios=[1.6, 1])
        if t.stance:
            a.axvspan(t.stance[0], t.stance[1], color=STANCE_COLOUR, lw=0, zorder=0, label="stance")
        for c in cols:
            if c in top:
                _draw_sim(a, act[c], "mesh", colour=f"C{top.index(c)}", label=pretty(c[:-len("_reserve")]))
            else:
                a.plot(act.index, act[c], color="0.6", lw=0.6, zorder=1)
        a.set_xlabel("time [s]")
        a.set_ylabel("reserve moment [N m]")
        a.set_title(f"reserves at the mesh points (coloured: the {len(top)} largest)")
        a.grid(alpha=0.3, lw=0.5)
        a.margins(x=0)
        a.legend(loc="best", fontsize=8, frameon=False)
        b.barh([pretty(c[:-len("_reserve")]) for c in peak.index], peak.to_numpy(), color=SIM_COLOUR)
        b.set_xlabel("peak |reserve| [N m]")
        b.set_title("peak over the window")
        b.tick_params(axis="y", labelsize=7.5)
        b.grid(axis="x", alpha=0.3, lw=0.5)
        fig.suptitle(f"{t.trial}: reserve actuators", fontweight="bold")
        path = os.path.join(t.output, f"{t.trial}_reserves.png")
        fig.savefig(path, dpi=DPI)
        plt.close(fig)
    caption = ("Reserve actuators (the torque the muscles leave to each coordinate), at the mesh points; right: the "
               "peak magnitude of each over the window. Small reserves mean the muscles carry the moments. "
               "Grey: stance.")
    return Figure(path, "reserve actuators", caption)


def activations(t, side="r", count=12):
    """The `count` most active MTUs of one side over the window (simulation only)."""
    act = t.act_sim
    if act is None or act.empty:
        return None
    names = [c for c in act.columns if c.endswith("_" + side)] or list(act.columns)
    top = sorted(names, key=lambda c: -act[c].max())[:count]
    panels = [Panel(c, "activation [-]", None, act[c], t.act_style, (0, 1.05)) for c in top]
    path = os.path.join(t.output, f"{t.trial}_activations.png")
    side_name = {"r": "right", "l": "left"}.get(side, side)
    time_figure(panels, path, f"{t.trial}: the {len(top)} most active MTUs ({side_name} side)",
                t.stance, None, t.sim_label(t.act_style), t.act_style, ncols=4, size=(2.6, 1.8))
    caption = (f"Simulated activations of the {len(top)} MTUs of the {side_name} side with the "
               f"highest peak ({t.where(t.act_style)}). Grey: stance.")
    return Figure(path, "activations", caption)


def emg(t):
    """EMG envelopes of the data against the mean simulated activation of the MTUs each channel maps to."""
    channels = t.summary["trials"][t.trial].get("emg", {})
    if not channels or (t.emg_data is None and t.act_sim is None):
        return None
    panels = []
    for ch, v in channels.items():
        muscles = [m for m in v.get("muscles", []) if t.act_sim is not None and m in t.act_sim.columns]
        r = v.get("correlation")
        r_text = f"r = {r:.2f}" if isinstance(r, (int, float)) and r == r else "r = –"
        who = ", ".join(muscles) if len(muscles) <= 2 else f"{muscles[0]} … ({len(muscles)} MTUs)"
        panels.append(Panel(f"{ch}   {r_text}\n{who}", "EMG, activation [-]", _column(t.emg_data, ch),
                            t.act_sim[muscles].mean(axis=1) if muscles else None, t.act_style, (0, 1.05)))
    path = os.path.join(t.output, f"{t.trial}_emg.png")
    data_label = "EMG envelope " + t.data_label("emg")[len("data "):]
    time_figure(panels, path, f"{t.trial}: EMG envelopes against simulated activations", t.stance, data_label,
                "simulation: mean activation of the mapped MTUs", t.act_style, ncols=4, size=(2.6, 2.1))
    caption = ("EMG envelopes (normalised to their maxima, black) against the mean simulated activation of the MTUs "
               f"each channel is mapped to ({t.where(t.act_style)}); r: the Pearson correlation over the window "
               "(summary.json). The envelope's scale is its own maximum, the activation's is absolute. Grey: stance.")
    return Figure(path, "EMG and activations", caption)


def contact_layout(folder, output):
    """The contact spheres in their segments' frames (x anterior, z lateral), with calibration bounds."""
    f = os.path.join(folder, "contact_layout.xml")
    if not os.path.exists(f):
        return None
    root = ET.parse(f).getroot()
    radius = float(root.findtext("radius") or "0.02")
    spheres = {}
    for s in root.iter("Sphere"):
        body = s.get("body") or s.findtext("body") or "?"
        xyz = lambda tag: [float(v) for v in s.findtext(tag).split()] if s.findtext(tag) else None
        spheres.setdefault(body, []).append((s.get("name") or "", xyz("location") or [0, 0, 0], xyz("lower"),
                                             xyz("upper")))
    if not spheres:
        return None
    from matplotlib.patches import Circle, Rectangle

    plt = _pyplot()
    bodies = sorted(spheres, key=lambda b: ("toe" in b, b))
    on_bound = []
    with plt.rc_context(_STYLE):
        fig, axes = plt.subplots(1, len(bodies), figsize=(4.6 * len(bodies), 4.0), squeeze=False, layout="constrained")
        for ax, body, colour in zip(axes.flat, bodies, ["tab:green", "tab:orange", "tab:blue", "tab:purple"]):
            for name, loc, lower, upper in spheres[body]:
                bound = _on_bound(loc, lower, upper)
                if bound:
                    on_bound.append(f"{name} ({', '.join(bound)})")
                ax.add_patch(Circle((loc[0], loc[2]), radius, facecolor=colour, alpha=0.35, lw=0))
                if bound:
                    ax.add_patch(Circle((loc[0], loc[2]), radius, fill=False, ec="#c62828", lw=1.5))
                ax.plot(loc[0], loc[2], "o", color=colour, ms=3)
                ax.annotate(name, (loc[0], loc[2]), xytext=(3, 3), textcoords="offset points", fontsize=8)
                if lower and upper:
                    ax.add_patch(Rectangle((lower[0], lower[2]), upper[0] - lower[0], upper[2] - lower[2], fill=False,
                                           ls="--", lw=0.7, color=colour))
            ax.set_aspect("equal")
            ax.autoscale_view()
            ax.margins(0.1)
            ax.set_xlabel(f"x in the {body} frame, anterior [m]")
            ax.set_ylabel("z, to the right [m]")
            ax.set_title(body)
            ax.grid(alpha=0.3, lw=0.5)
        fig.suptitle(f"Contact spheres (radius {radius:g} m; dashed: calibration bounds, red ring: on a bound)",
                     fontweight="bold")
        path = os.path.join(output, "contact_layout.png")
        fig.savefig(path, dpi=DPI)
        plt.close(fig)
    stiff = root.findtext("stiffness/value")
    diss = root.findtext("dissipation/value")
    extra = ""
    if stiff and diss:
        extra = f" Stiffness {float(stiff):.4g} N/m², dissipation {float(diss):.4g} s/m."
    caption = ("Centres of the contact spheres in the frame of the segment each is fixed to (seen from above), drawn "
               f"to scale, with the box each centre may move in when calibrated.{extra}")
    if on_bound:
        caption += f" On a bound of x or z (red ring): {'; '.join(on_bound)}."
    return Figure(path, "contact layout", caption)


def _on_bound(loc, lower, upper, tol=1e-3):
    """Which of x, z of a sphere centre lie within tol of their box's width of a bound: ['x upper', ...]."""
    if not lower or not upper:
        return []
    out = []
    for i, axis in ((0, "x"), (2, "z")):
        width = max(upper[i] - lower[i], 1e-12)
        if abs(loc[i] - lower[i]) <= tol * width:
            out.append(f"{axis} lower")
        elif abs(upper[i] - loc[i]) <= tol * width:
            out.append(f"{axis} upper")
    return out
