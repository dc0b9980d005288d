"""Figures of a gait study (the kinds seed 001 shows as Figs. 14-17).

Cases are grouped by their sweep values other than the spring mode, so that
one figure shows, e.g., the free and the catalogue designs at one speed. The
"spring" of a case is its knee design (``knee_rate``, ``knee_balance_point``
in ``cases.csv``), the one its profile was computed with. Sign convention
(README): the spring's torque on the limb is ``-k (phi - phi0)``, so it
supplies ``k (phi0 - phi)`` of the joint torque and the drive the rest.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
from matplotlib import colormaps

from ..optimise import status as st
from ..study.tasks.gait import SEED001_END_STOPS
from .figure import Plot, new_figure
from .results import Results, groups, sweep_label, title
from .units import axis_label, unit, words

MODE = "task.spring.mode"
_MODE_COLOURS = {"free": "C0", "catalogue": "C1"}
_CATALOGUE_STYLE = tuple(zip(("s", "^", "D", "v", "P", "h"), ("C1", "C2", "C4", "C5", "C6", "C8")))
_BINDING = 0.5  # [% of limit] a margin this close to zero is binding (solver tolerances)
_ZOOM_FRACTION = 0.3  # inset when the free front spans less than this share of both axes


def _mode(results: Results, case_id: str) -> str:
    return results.case_config(case_id)["task"]["spring"]["mode"]


def _colour(mode: str) -> str:
    return _MODE_COLOURS.get(mode, "C2")


def _knee(results: Results, case_id: str) -> tuple[float, float] | None:
    """(rate, balance point) of the case's knee design; None if it has no spring."""
    row = results.case(case_id)
    k, phi0 = row.get("knee_rate", np.nan), row.get("knee_balance_point", np.nan)
    return (float(k), float(phi0)) if np.isfinite(k) and np.isfinite(phi0) and k > 0 else None


def _spring_text(spring: tuple[float, float]) -> str:
    return f"k = {spring[0]:.1f} N m/rad, φ0 = {spring[1]:.3f} rad"


def _joint(results: Results) -> str:
    return results.config["task"].get("joint", "joint")


def _cycle(results: Results, case_id: str) -> np.ndarray:
    """Profile time as per cent of the gait cycle."""
    return 100.0 * results.profiles[case_id]["t"].to_numpy() / results.case(case_id)["period_s"]


def _with_profile(results: Results, case_ids: list[str]) -> list[str]:
    return [c for c in case_ids if c in results.profiles]


def _profile_groups(results: Results):
    """Per group of cases (by spring mode) that has profiles: label, slug, those cases and a new figure, axes."""
    for label, slug, cids in groups(results, (MODE,)):
        cids = _with_profile(results, cids)
        if cids:
            fig = new_figure()
            yield label, slug, cids, fig, fig.add_subplot()


# ---------------------------------------------------------------- Pareto fronts

def _successful(designs: pd.DataFrame) -> pd.DataFrame:
    return designs[designs["status"].map(st.is_success)]


def _scatter(ax, rows: pd.DataFrame, a: str, b: str, **style) -> None:
    if not rows.empty:  # an empty scatter would still get a legend entry
        ax.scatter(rows[a], rows[b], **style)


def _draw_designs(ax, designs: dict[str, pd.DataFrame], modes: dict[str, str], a: str, b: str,
                  labelled: bool) -> None:
    """Designs of the cases in the (a, b) plane: free fronts, catalogue springs, rigid, knees."""
    def name(text):
        return text if labelled else f"_{text}"  # a leading underscore keeps it out of the legend

    rigid = pd.concat([d[d["set"] == "rigid"] for d in designs.values()]).head(1)
    _scatter(ax, rigid, a, b, marker="X", s=70, c="k", zorder=5, label=name("rigid drive"))
    for cid, d in designs.items():
        mode = modes[cid]
        springs = d[d["set"] != "rigid"]
        nd = springs["non_dominated"].astype(bool)
        if mode == "catalogue":
            for (rate, rows), (marker, c) in zip(springs.groupby("rate", sort=True), _CATALOGUE_STYLE):
                r_nd = rows["non_dominated"].astype(bool)
                text = name(f"catalogue {rate:g} N m/rad")
                _scatter(ax, rows[r_nd], a, b, marker=marker, s=36, c=c, edgecolors="k", linewidths=0.5,
                         zorder=4, label=text)
                _scatter(ax, rows[~r_nd], a, b, marker=marker, s=36, facecolors="none", edgecolors=c,
                         zorder=4, label=text if not r_nd.any() else "_")
            if labelled and not springs.empty:
                ax.scatter([], [], marker="o", s=36, facecolors="none", edgecolors="0.3",
                           label="open: dominated (catalogue)")
        else:
            _scatter(ax, springs[~nd], a, b, s=14, c="0.78", zorder=2, label=name(f"{mode} spring, dominated"))
            _scatter(ax, springs[nd], a, b, s=14, c=_colour(mode), zorder=3,
                     label=name(f"{mode} spring, non-dominated"))
            front = springs[springs["set"] == f"front {a} vs {b}"].sort_values(a)
            if not front.empty:
                ax.plot(front[a], front[b], c=_colour(mode), lw=1.0, zorder=3,
                        label=name(f"ε-front {words(a)} vs {words(b)}"))
        _scatter(ax, d[d["knee"].astype(bool)], a, b, marker="*", s=190,
                 c="C3" if mode != "catalogue" else "none", edgecolors="C3", linewidths=1.2, zorder=6,
                 label=name(f"knee ({mode})"))


def _zoom(ax, designs: dict[str, pd.DataFrame], modes: dict[str, str], a: str, b: str) -> None:
    """Inset on the free non-dominated designs when they are too small to read on the full axes."""
    nd = [d[d["non_dominated"].astype(bool) & (d["set"] != "rigid")] for c, d in designs.items()
          if modes[c] != "catalogue"]
    nd = pd.concat(nd) if nd else pd.DataFrame()
    if nd.empty:
        return
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    (fx0, fx1), (fy0, fy1) = (nd[a].min(), nd[a].max()), (nd[b].min(), nd[b].max())
    if (fx1 - fx0) > _ZOOM_FRACTION * (x1 - x0) or (fy1 - fy0) > _ZOOM_FRACTION * (y1 - y0):
        return
    # the inset goes to the corner of the axes with the fewest designs under it
    pts = pd.concat(designs.values())[[a, b]].to_numpy()
    u, v = (pts[:, 0] - x0) / (x1 - x0), (pts[:, 1] - y0) / (y1 - y0)
    corners = [(0.05, 0.05), (0.55, 0.05), (0.05, 0.53), (0.55, 0.53)]
    left, bottom = min(corners, key=lambda c: np.sum((u > c[0] - 0.05) & (u < c[0] + 0.45)
                                                     & (v > c[1] - 0.05) & (v < c[1] + 0.47)))
    inset = ax.inset_axes([left, bottom, 0.4, 0.42])
    _draw_designs(inset, designs, modes, a, b, labelled=False)
    pad_x = max(0.12 * (fx1 - fx0), 0.01 * (x1 - x0))
    pad_y = max(0.12 * (fy1 - fy0), 0.01 * (y1 - y0))
    inset.set(xlim=(fx0 - pad_x, fx1 + pad_x), ylim=(fy0 - pad_y, fy1 + pad_y))
    inset.tick_params(labelsize=6.5)
    inset.set_title("free front, zoomed", fontsize=7, pad=2)
    ax.indicate_inset_zoom(inset, edgecolor="0.35")


def pareto_fronts(results: Results) -> list[Plot]:
    """2-D fronts per group and objective pair (pairwise projections for three or more).

    Dominated designs grey (free) or hollow (catalogue); the knee a star; each
    catalogue spring its own marker; the rigid drive a black cross; the
    epsilon-constraint front of the pair a line.
    """
    plots = []
    for label, slug, cids in groups(results, (MODE,)):
        objectives = results.case_config(cids[0])["task"]["objectives"]
        designs = {c: _successful(results.designs(c)) for c in cids}
        modes = {c: _mode(results, c) for c in cids}
        for a, b in itertools.combinations(objectives, 2):
            fig = new_figure()
            ax = fig.add_subplot()
            _draw_designs(ax, designs, modes, a, b, labelled=True)
            ax.set(xlabel=axis_label(a), ylabel=axis_label(b))
            fig.suptitle(title(results, label, f"{words(a)} vs {words(b)}"))
            _zoom(ax, designs, modes, a, b)
            fig.legend(loc="outside right center")
            plots.append(Plot(f"pareto_{slug}_{a}-{b}", "Pareto fronts",
                              f"Designs{' of ' + label if label else ''} in the {a} / {b} plane", fig))
    return plots


# ---------------------------------------------------------------- time series

def _over_cycle(results: Results, column: str, ylabel: str, what: str, name: str) -> list[Plot]:
    """``<column>_rigid`` and ``<column>_spring`` of every case of a group over the gait cycle."""
    plots = []
    for label, slug, cids, fig, ax in _profile_groups(results):
        rigid = results.profiles[cids[0]][f"{column}_rigid"]
        u = unit(f"{column}_rigid")
        ax.plot(_cycle(results, cids[0]), rigid, c="k", label=f"rigid drive (peak {rigid.abs().max():.1f} {u})")
        for cid in cids:
            spring = _knee(results, cid)
            if spring is None:
                continue
            y = results.profiles[cid][f"{column}_spring"]
            mode = _mode(results, cid)
            ax.plot(_cycle(results, cid), y, c=_colour(mode), ls="-" if mode == "free" else "--",
                    label=f"{mode} knee spring, {_spring_text(spring)} (peak {y.abs().max():.1f} {u})")
        ax.axhline(0.0, c="0.5", lw=0.6)
        ax.set(xlabel="gait cycle [%]", ylabel=ylabel, xlim=(0, 100))
        fig.suptitle(title(results, label, f"{_joint(results)} {what}"))
        ax.legend(loc="best")
        plots.append(Plot(f"{name}_{slug}", f"{what[0].upper()}{what[1:]}",
                          f"{_joint(results).capitalize()} {what}{' of ' + label if label else ''}, rigid and with the "
                          "knee springs", fig))
    return plots


def torque_over_cycle(results: Results) -> list[Plot]:
    """Drive torque over the gait cycle, rigid vs with spring, per group (seed 001 Fig. 14)."""
    return _over_cycle(results, "tau_drive", "drive torque at the joint [N m]", "drive torque over the gait cycle",
                       "torque")


def power_over_cycle(results: Results) -> list[Plot]:
    """Electrical power over the gait cycle, rigid vs with spring, per group (seed 001 Fig. 15)."""
    return _over_cycle(results, "power", "electrical power P = i (R i + K n qd) [W]",
                       "electrical power over the gait cycle", "power")


def torque_angle(results: Results) -> list[Plot]:
    """Torque-angle characteristic with the spring lines, per group (seed 001 Fig. 16)."""
    plots = []
    for label, slug, cids, fig, ax in _profile_groups(results):
        p = results.profiles[cids[0]]
        ax.plot(p["phi"], p["tau_joint"], c="k", label="joint torque τ_joint (rigid drive)")
        for cid in cids:
            spring = _knee(results, cid)
            if spring is None:
                continue
            k, phi0 = spring
            prof, mode = results.profiles[cid], _mode(results, cid)
            phi = np.linspace(prof["phi"].min(), prof["phi"].max(), 50)
            ax.plot(phi, k * (phi0 - phi), c=_colour(mode), ls="--", lw=2.0,
                    label=f"{mode} knee spring k (φ0 − φ), {_spring_text(spring)}")
            ax.plot(prof["phi"], prof["tau_motor_spring"], c=_colour(mode), lw=1.0,
                    label=f"motor torque with the {mode} spring, τ_joint + k (φ − φ0)")
        ax.axhline(0.0, c="0.5", lw=0.6)
        ax.set(xlabel=f"{_joint(results)} angle φ [rad] (flexion +)", ylabel="torque on the limb [N m]")
        fig.suptitle(title(results, label, f"{_joint(results)} torque-angle characteristic"))
        ax.legend(loc="best")
        plots.append(Plot(f"torque_angle_{slug}", "Torque-angle characteristic",
                          f"Joint torque against angle{' for ' + label if label else ''}, with the torque the "
                          "knee springs supply", fig))
    return plots


# ---------------------------------------------------------------- summaries

def reductions(results: Results) -> list[Plot]:
    """Bar chart: reduction of each objective by the best spring, per case (seed 001 Fig. 17)."""
    ok = results.ok_cases()
    objectives = [o for o in results.config["task"]["objectives"] if f"reduction_{o}_pct" in ok]
    if ok.empty or not objectives:
        return []
    fig = new_figure()
    ax = fig.add_subplot()
    grouped = groups(results, (MODE,))
    width, x = 0.8 / len(ok), np.arange(len(objectives))
    j = 0
    for i, (label, _, cids) in enumerate(grouped):
        colour = colormaps["viridis"](0.15 + 0.7 * i / max(len(grouped) - 1, 1))  # dark to light with the sweep
        for cid in cids:
            mode = _mode(results, cid)
            values = [results.case(cid)[f"reduction_{o}_pct"] for o in objectives]
            bars = ax.bar(x - 0.4 + (j + 0.5) * width, values, width, color=colour, edgecolor="k", linewidth=0.5,
                          hatch="///" if mode == "catalogue" else None,
                          label=f"{label}, {mode}" if label else mode)
            ax.bar_label(bars, fmt="%.0f", fontsize=6.5, padding=1)
            j += 1
    ax.set_xticks(x, [o.replace("_", " ") for o in objectives])
    ax.axhline(0.0, c="k", lw=0.6)
    ax.set(xlabel="objective", ylabel="reduction against the rigid drive [%]")
    fig.suptitle(f"{results.study}: reduction by the spring (best design per objective)")
    ax.margins(y=0.12)
    fig.legend(loc="outside right center")
    return [Plot("reductions", "Reductions", "Reduction of each objective by the best spring design, "
                 "free (plain) and catalogue (hatched)", fig)]


def _percent(value: float) -> str:
    return f"{round(value, 1) + 0.0:.1f}"  # + 0.0: no "-0.0"


def constraint_margins(results: Results) -> list[Plot]:
    """Current, speed, range-of-motion and deflection margins of the knee design over the cycle, per case.

    Margins in per cent of their limit; the one with the smallest minimum is
    drawn thick with its minimum marked and called binding within
    ``_BINDING`` per cent of zero; below zero is violated.
    """
    plots = []
    for cid in _with_profile(results, list(results.ok_cases()["case_id"])):
        task = results.case_config(cid)["task"]
        p = results.profiles[cid]
        margins = {
            f"current (limit {task['motor']['current_limit']:g} A)":
                1 - p["current_spring"].abs() / task["motor"]["current_limit"],
            f"joint speed (limit {task['motor']['speed_limit']:g} rad/s)":
                1 - p["qd"].abs() / task["motor"]["speed_limit"],
        }
        if "rom_margin" in p:  # distance to the nearer end stop, of the range of motion
            lo, hi = task["rom"] or SEED001_END_STOPS[task["joint"]]
            margins[f"range of motion ({lo:g} to {hi:g} rad)"] = p["rom_margin"] / (hi - lo)
        spring = _knee(results, cid)
        if spring is not None:
            limit = task["spring"]["max_deflection"]
            margins[f"spring deflection (limit {limit:g} rad)"] = 1 - (p["phi"] - spring[1]).abs() / limit
        smallest = min(margins, key=lambda m: margins[m].min())
        fig = new_figure()
        ax = fig.add_subplot()
        cycle = _cycle(results, cid)
        for (name, m), c in zip(margins.items(), ("C0", "C1", "C3", "C2")):
            m = 100 * m.to_numpy()
            if name == smallest:
                i = int(np.argmin(m))
                state = "violated" if m[i] < -_BINDING else "binding" if m[i] < _BINDING else "smallest"
                ax.plot(cycle, m, c=c, lw=2.8, label=f"{name}: min {_percent(m[i])} %, {state}")
                ax.plot(cycle[i], m[i], "o", ms=8, mfc="none", mec="C3", mew=1.6, label="_smallest")
            else:
                ax.plot(cycle, m, c=c, lw=1.2, label=f"{name}: min {_percent(m.min())} %")
        lo = min(-10.0, min(100 * m.min() for m in margins.values()) - 5)
        ax.axhspan(lo, 0.0, color="C3", alpha=0.08, label="violated")
        ax.axhline(0.0, c="C3", lw=0.8)
        ax.set(xlabel="gait cycle [%]", ylabel="margin [% of limit]", xlim=(0, 100), ylim=(lo, 105))
        fig.suptitle(title(results, sweep_label(results, cid), "constraint margins\n")
                     + (f"knee spring {_spring_text(spring)}" if spring else "rigid drive (no knee spring)"))
        fig.legend(loc="outside lower center", ncols=2)
        plots.append(Plot(f"margins_{cid}", "Constraint margins",
                          f"Constraint margins over the cycle of case {cid}; smallest: {smallest}", fig))
    return plots
