"""Figures of the sit-to-stand and squat timing studies (kinds ``sit_to_stand``, ``squat_timing``).

Per case: joint angles and per-leg torques over the motion (profile columns
``t_s``, ``<joint>_rad``, ``<joint>_torque_per_leg_Nm``) and the timing front
(Pareto rows: duration vs energy and vs peak torque, the TOPP-RA fastest
timing marked). Over the study: the crutch effect, peak knee and hip torque
per kg of the subject against the crutch fraction (``cases.csv``), one line
per group of the other sweep values (e.g. per subject mass). With
``task.codesign`` enabled: energy against the duration with and without the
optimised parallel springs (Pareto rows ``source`` "codesign none" / "codesign
free"), one colour per case.
"""

from __future__ import annotations

import numpy as np

from ..optimise import status as st
from .figure import Plot, new_figure
from .results import Results, groups, sweep_label, title

JOINTS = ("ankle", "knee", "hip")
CRUTCH = "task.crutch_fraction"
_JOINT_COLOURS = {"ankle": "C2", "knee": "C0", "hip": "C1"}
_BINDING = 0.5  # [% of limit] a margin this close to zero is binding (TOPP-RA runs at its limits)
CODESIGN = ("codesign none", "codesign free")


def _timing_rows(d):
    """Pareto rows of the timing front (without the co-design rows)."""
    return d[~d["source"].isin(CODESIGN)] if "source" in d else d


def joint_profiles(results: Results) -> list[Plot]:
    """Per case: joint angles [deg] and per-leg joint torques [N m] over the motion."""
    plots = []
    for cid in results.ok_cases()["case_id"]:
        p = results.profiles.get(cid)
        if p is None or "t_s" not in p:
            continue
        joints = [j for j in JOINTS if f"{j}_rad" in p]
        if not joints:
            continue
        fig = new_figure()
        top, bottom = fig.subplots(2, 1, sharex=True)
        for j in joints:
            top.plot(p["t_s"], np.degrees(p[f"{j}_rad"]), c=_JOINT_COLOURS[j], label=j)
            if f"{j}_torque_per_leg_Nm" in p:
                bottom.plot(p["t_s"], p[f"{j}_torque_per_leg_Nm"], c=_JOINT_COLOURS[j], label=j)
        bottom.axhline(0.0, c="0.5", lw=0.6)
        top.set(ylabel="joint angle [deg]")
        bottom.set(xlabel="time [s]", ylabel="torque per leg [N m]")
        top.legend(loc="best", ncols=3)
        fig.suptitle(title(results, sweep_label(results, cid), "joint angles and torques"))
        plots.append(Plot(f"joints_{cid}", "Joint angles and torques",
                          f"Joint angles and joint torques per leg over the motion of case {cid}", fig))
    return plots


def crutch_effect(results: Results) -> list[Plot]:
    """Peak knee and hip torque per kg against the crutch fraction, one line per group (e.g. subject mass)."""
    ok = results.ok_cases()
    if CRUTCH not in results.sweep or ok["crutch_fraction"].nunique() < 2 \
            or not {"peak_knee_Nm_per_kg", "peak_hip_Nm_per_kg"} <= set(ok):
        return []
    fig = new_figure()
    axes = fig.subplots(1, 2, sharex=True)
    grouped = groups(results, (CRUTCH,))
    for i, (label, _, cids) in enumerate(grouped):
        rows = ok.set_index("case_id").loc[cids].sort_values("crutch_fraction")
        for ax, joint in zip(axes, ("knee", "hip")):
            ax.plot(rows["crutch_fraction"], rows[f"peak_{joint}_Nm_per_kg"], marker="o", ms=3.5,
                    c=f"C{i % 10}", label=label or "all cases")
    for ax, joint in zip(axes, ("knee", "hip")):
        ax.set(xlabel="crutch force [fraction of body weight]", ylabel=f"peak {joint} torque per leg [N m/kg]",
               title=f"{joint}")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside right center")
    fig.suptitle(title(results, "", "peak joint torque per kg vs crutch support"))
    return [Plot("crutch_effect", "Crutch effect",
                 "Peak knee and hip torque per leg and kg of the subject against the crutch force, "
                 "one line per value of the other swept fields", fig)]


def timing_fronts(results: Results) -> list[Plot]:
    """Per case: duration vs energy and vs peak torque of the timing designs, TOPP-RA fastest marked."""
    plots = []
    for cid in results.ok_cases()["case_id"]:
        d = _timing_rows(results.designs(cid))
        if d.empty or not {"duration", "energy", "peak_torque"} <= set(d):
            continue
        d = d[d["status"].map(st.is_success)] if "status" in d else d
        d = d[np.isfinite(d["duration"]) & np.isfinite(d["energy"])]
        if d.empty:
            continue
        front = d[d["pareto"].astype(bool)] if "pareto" in d else d
        rest = d.drop(front.index)
        topp = d[d["source"] == "toppra"] if "source" in d else d.iloc[:0]
        fig = new_figure()
        axes = fig.subplots(1, 2, sharex=True)
        for ax, y, ylabel in zip(axes, ("energy", "peak_torque"), ("energy [J]", "peak drive torque [N m]")):
            if not rest.empty:
                ax.scatter(rest["duration"], rest[y], s=16, c="0.75", label="dominated")
            f = front.sort_values("duration")
            if not f.empty:
                ax.plot(f["duration"], f[y], c="C0", lw=0.8, marker="o", ms=4, label="non-dominated")
            if not topp.empty:
                ax.scatter(topp["duration"], topp[y], marker="*", s=170, c="C3", edgecolors="k", linewidths=0.5,
                           zorder=5, label=f"TOPP-RA fastest ({topp['duration'].iloc[0]:.2f} s)")
            ax.set(xlabel="duration [s]", ylabel=ylabel)
        axes[0].legend(loc="best")
        fig.suptitle(title(results, sweep_label(results, cid), "timing front"))
        plots.append(Plot(f"timing_{cid}", "Timing fronts",
                          f"Timing designs of case {cid}: energy and peak drive torque against the duration; "
                          "the star is the fastest feasible timing (TOPP-RA)", fig))
    return plots



def codesign_energy(results: Results) -> list[Plot]:
    """Energy against the duration without springs (dashed) and with the optimised springs (solid), per case.

    Fixed-duration co-design rows as lines, the free-duration optimum of each
    as a marker; empty without co-design rows.
    """
    p = results.pareto
    if p.empty or "source" not in p or not p["source"].isin(CODESIGN).any():
        return []
    p = p[p["source"].isin(CODESIGN) & p["status"].map(st.is_success)]
    p = p[np.isfinite(p["duration"]) & np.isfinite(p["energy"])]
    if p.empty:
        return []
    fig = new_figure()
    ax = fig.subplots()

    def split(r):
        free_t = r["objective"].str.contains("free duration")
        return r[~free_t].sort_values("duration"), r[free_t]
    cases = [(i, cid, p[p["case_id"] == cid]) for i, cid in enumerate(results.ok_cases()["case_id"])]
    cases = [c for c in cases if not c[2].empty]
    rigid = [split(r[r["source"] == CODESIGN[0]]) for _, _, r in cases]
    # the rigid front does not depend on the spring settings: drawn once when every case has the same
    xy = ["duration", "energy"]
    same = all(len(f) == len(rigid[0][0]) and np.allclose(f[xy], rigid[0][0][xy]) for f, _ in rigid)
    for n, (i, cid, rows) in enumerate(cases):
        colour, label = f"C{i % 10}", sweep_label(results, cid) or cid
        for source, style in zip(CODESIGN, ("--", "-")):
            fixed, free = split(rows[rows["source"] == source])
            sprung = source == CODESIGN[1]
            if not sprung and same and n > 0:
                continue
            c = "k" if not sprung and same else colour
            name = "no springs (every case)" if not sprung and same else \
                f"{label}, {'with springs' if sprung else 'no springs'}"
            ax.plot(fixed["duration"], fixed["energy"], ls=style, c=c, marker="o", ms=3.5, label=name)
            ax.scatter(free["duration"], free["energy"], marker="*" if sprung else "D",
                       s=90, c=c, edgecolors="k", linewidths=0.5, zorder=5)
    ax.set(xlabel="duration [s]", ylabel="supplied energy [J]", ylim=(0, None))
    ax.legend(loc="best", fontsize="small")
    fig.suptitle(title(results, "", "what the parallel springs buy"))
    return [Plot("codesign_energy", "Co-design: what the springs buy",
                 "Supplied energy against the movement duration with rigid drives (dashed) and with the knee "
                 "and hip parallel springs optimised at each duration (solid), one colour per case; markers: "
                 "the free-duration optimum (diamond rigid, star sprung)", fig)]


def fastest_margins(results: Results) -> list[Plot]:
    """Current and speed margins of each drive over the fastest (TOPP-RA) motion, per case.

    From the profile's ``fastest_<limit>_<joint>_pct`` utilisation columns (checked through
    the dynamics): margin = 100 - utilisation [% of the limit]; the smallest is drawn thick,
    binding within ``_BINDING`` per cent of zero.
    """
    plots = []
    for cid in results.ok_cases()["case_id"]:
        p = results.profiles.get(cid)
        if p is None or "fastest_t_s" not in p:
            continue
        cols = [c for c in p.columns if c.startswith("fastest_") and c.endswith("_pct")]
        margins = {c.removeprefix("fastest_").removesuffix("_pct").replace("_", " "): 100.0 - p[c].to_numpy()
                   for c in cols}
        t = p["fastest_t_s"].to_numpy()
        smallest = min(margins, key=lambda k: margins[k].min())
        fig = new_figure()
        ax = fig.add_subplot()
        for name, m in margins.items():
            if name == smallest:
                i = int(np.argmin(m))
                state = "violated" if m[i] < -_BINDING else "binding" if m[i] < _BINDING else "smallest"
                ax.plot(t, m, lw=2.8, label=f"{name}: min {m[i]:.1f} %, {state}")
                ax.plot(t[i], m[i], "o", ms=8, mfc="none", mec="C3", mew=1.6, label="_smallest")
            else:
                ax.plot(t, m, lw=1.2, label=f"{name}: min {m.min():.1f} %")
        ax.axhline(0.0, c="C3", lw=0.8)
        ax.set(xlabel="time [s]", ylabel="margin [% of limit]", xlim=(t[0], t[-1]), ylim=(-5, 105))
        ax.legend(loc="best", fontsize=7)
        fig.suptitle(title(results, sweep_label(results, cid), "drive margins over the fastest motion"))
        plots.append(Plot(f"fastest_margins_{cid}", "Drive margins over the fastest motion",
                          f"Current and speed margins of the drives over the TOPP-RA motion of case {cid} "
                          f"({t[-1]:.2f} s), through the dynamics; thick: the smallest ({smallest})", fig))
    return plots
