"""Figures of the hydraulic squat study (kind ``hydraulic_squat``, seed 000 Figs. 1 and 6).

Per case: a stick figure of the limb (foot, shank, thigh, trunk) at several
poses of the case's motion with the ankle, knee and hip cylinders drawn
between their pins and their forces as arrows, for the optimum of the first
objective (pareto row ``kind == "optimum"``); and the forces and chamber
pressures per cylinder over the motion (profile) with their limits. The
geometry is rebuilt from the case's resolved config
(:func:`exoopt.study.tasks.hydraulic.build_problem`).
"""

from __future__ import annotations

import numpy as np

from ..actuators.hydraulic_cylinder import Mount, pin_vectors
from ..dynamics.tree import kinematics
from .figure import Plot, new_figure
from .gait_plots import _BINDING, _percent
from .results import Results, sweep_label, title

COORDS = ("lower_along", "lower_across", "upper_along", "upper_across")
_COLOURS = {"ankle": "C2", "knee": "C0", "hip": "C1"}
N_POSES = 4
_FOOT = (-0.06, 0.18)  # heel and toe ahead of the ankle, drawing only [m]


def _problem(results: Results, case_id: str):
    from ..study.config import Study
    from ..study.tasks.hydraulic import build_problem

    return build_problem(Study.model_validate(results.case_config(case_id)))


def _optimum_mounts(results: Results, case_id: str, names) -> tuple[str, tuple[Mount, ...]] | None:
    d = results.designs(case_id)
    if d.empty or "kind" not in d:
        return None
    first = results.case_config(case_id)["task"].get("objectives", ["peak_force"])[0]
    rows = d[(d["kind"] == "optimum") & (d["objective"] == first)]
    if rows.empty:
        rows = d[d["kind"] == "optimum"]
    if rows.empty:
        return None
    row = rows.iloc[0]
    cols = [f"{n}_{c}_m" for n in names for c in COORDS]
    if not all(c in row and np.isfinite(row[c]) for c in cols):
        return None
    return str(row["objective"]), tuple(Mount(*(float(row[f"{n}_{c}_m"]) for c in COORDS)) for n in names)


def _optima(results: Results):
    """Per case with a design: (case id, problem, objective, mounts, evaluation) of the optimum of
    the first objective (the design the profile holds)."""
    for cid in results.ok_cases()["case_id"]:
        problem = _problem(results, cid)
        found = _optimum_mounts(results, cid, problem.names)
        if found is not None:
            objective, mounts = found
            yield cid, problem, objective, mounts, problem.evaluate(mounts)


def _rot(theta: float, v) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _pose(tree, q, trunk: float):
    """World points: ankle, knee, hip, shoulder; body angles."""
    zero = [0.0] * tree.n_dof
    k = kinematics(tree, list(q), zero, zero, velocities=False)
    joints = [np.array([float(k.ox[i]), float(k.oy[i])]) for i in range(tree.n_dof)]
    theta = [float(t) for t in k.theta]
    shoulder = joints[2] + _rot(theta[2], (0.0, trunk))
    return joints, theta, shoulder


def stick_figures(results: Results) -> list[Plot]:
    """Per case: the limb at several poses with the cylinders of the optimum and their force arrows."""
    plots = []
    for cid, problem, objective, mounts, ev in _optima(results):
        tree = problem.model.tree()
        q = problem.motion.select(tree.names).q
        idx = np.linspace(0, len(ev.t) - 1, N_POSES).round().astype(int)
        scale = 0.25 / max(float(np.max(np.abs(ev.force))), 1.0)  # [m/N]: the largest force is 0.25 m long
        fig = new_figure()
        axes = fig.subplots(1, N_POSES)
        points = []
        for ax, i in zip(axes, idx):
            joints, theta, shoulder = _pose(tree, q[i], problem.model.crutch_lever)
            ax.plot([_FOOT[0], _FOOT[1]], [0.0, 0.0], c="0.3", lw=3, solid_capstyle="round")
            chain = np.array([*joints, shoulder])
            points += [*chain, (_FOOT[0], 0.0), (_FOOT[1], 0.0)]
            ax.plot(chain[:, 0], chain[:, 1], c="k", lw=2.5, marker="o", ms=3.5, solid_capstyle="round",
                    label="shank, thigh, trunk" if i == idx[0] else "_")
            for c, (site, mount, name) in enumerate(zip(problem.sites, mounts, problem.names)):
                a, b0 = pin_vectors(site, mount)
                parent = tree.bodies[site.body].parent
                lower = joints[site.body] + _rot(theta[parent] if parent >= 0 else 0.0, a)
                upper = joints[site.body] + _rot(theta[site.body], b0)
                ax.plot(*zip(lower, upper), c=_COLOURS.get(name, f"C{c}"), lw=2.2,
                        label=f"{name} cylinder" if i == idx[0] else "_")
                u = (upper - lower) / np.linalg.norm(upper - lower)
                f = float(ev.force[i, c])  # > 0 push: on the upper pin along lower -> upper
                points += [lower, upper, upper + scale * f * u]
                ax.annotate("", xy=upper + scale * f * u, xytext=upper,
                            arrowprops=dict(arrowstyle="-|>", color="C3", lw=1.0, shrinkA=0, shrinkB=0))
            ax.set_title(f"t = {ev.t[i]:.2f} s", fontsize=8)
            ax.set_xlabel("x [m]")
        lo, hi = np.min(points, axis=0) - 0.05, np.max(points, axis=0) + 0.05
        for ax in axes:
            ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]))
            ax.set_aspect("equal", adjustable="box")
        for ax in axes[1:]:
            ax.tick_params(labelleft=False)
        axes[0].set_ylabel("height above the ankle [m]")
        axes[0].plot([], [], c="C3", lw=1.0, label=f"force on the upper pin (max {np.max(np.abs(ev.force)):.0f} N)")
        fig.legend(loc="outside lower center", ncols=3)
        fig.suptitle(title(results, sweep_label(results, cid), f"cylinder mounting, {objective} optimum"))
        plots.append(Plot(f"mounting_{cid}", "Cylinder mounting",
                          f"Limb of case {cid} at {N_POSES} poses of the motion with the ankle, knee and hip "
                          f"cylinders of the {objective} optimum between their pins; arrows: cylinder force "
                          "on the upper pin (one leg)", fig))
    return plots


def cylinder_loads(results: Results) -> list[Plot]:
    """Per case: force and chamber pressure of each cylinder over the motion, with their limits."""
    plots = []
    for cid in results.ok_cases()["case_id"]:
        p = results.profiles.get(cid)
        if p is None or "t" not in p:
            continue
        problem = _problem(results, cid)
        names = [n for n in problem.names if f"{n}_force_N" in p and f"{n}_pressure_MPa" in p]
        if not names:
            continue
        fig = new_figure()
        top, bottom = fig.subplots(2, 1, sharex=True)
        for c, name in enumerate(problem.names):
            if name not in names:
                continue
            colour, cyl, limit = _COLOURS.get(name, f"C{c}"), problem.cylinders[c], problem.pressure_limit(c)
            top.plot(p["t"], p[f"{name}_force_N"] / 1e3, c=colour, label=f"{name} ({cyl.name})")
            top.axhline(limit * cyl.cap_area / 1e3, c=colour, ls="--", lw=0.8)
            top.axhline(-limit * cyl.rod_area / 1e3, c=colour, ls=":", lw=0.8)
            bottom.plot(p["t"], p[f"{name}_pressure_MPa"], c=colour, label=name)
            bottom.axhline(limit / 1e6, c=colour, ls="--", lw=0.8,
                           label=f"{name} limit {limit / 1e6:g} MPa")
        top.axhline(0.0, c="0.5", lw=0.6)
        top.set(ylabel="force [kN] (push +)")
        top.plot([], [], c="0.4", ls="--", lw=0.8, label="push limit")
        top.plot([], [], c="0.4", ls=":", lw=0.8, label="pull limit")
        bottom.set(xlabel="time [s]", ylabel="chamber pressure [MPa]")
        top.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
        bottom.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
        fig.suptitle(title(results, sweep_label(results, cid), "cylinder forces and pressures (one leg)"))
        plots.append(Plot(f"cylinders_{cid}", "Cylinder forces and pressures",
                          f"Force and loaded-chamber pressure of each cylinder over the motion of case {cid} "
                          "at the optimum of the first objective, with the pressure limit min(p_max, p_supply) "
                          "and the push / pull forces it allows", fig))
    return plots


_MARGINS = (("stroke", "C0"), ("pressure", "C1"), ("speed", "C2"), ("transmission", "C4"))


def _margin_state(value: float) -> str:
    return "violated" if value < -_BINDING else "binding" if value < _BINDING else "smallest"


def constraint_margins(results: Results) -> list[Plot]:
    """Per case: stroke, pressure, speed and transmission-angle margins of each cylinder over the motion.

    At the optimum of the first objective (the profile's design), from
    :func:`~exoopt.actuators.hydraulic_cylinder.margins` via
    :meth:`~exoopt.optimise.mounting.MountingProblem.evaluate`, in per cent of
    their limit (stroke: the nearer of L_min, L_max, in per cent of the stroke;
    transmission: of the minimum angle). Per cylinder the smallest is drawn
    thick with its minimum marked, binding within ``_BINDING`` per cent of
    zero, violated below.
    """
    plots = []
    for cid, problem, objective, _, ev in _optima(results):
        t = np.asarray(ev.t)
        per_cyl = []
        for c in range(len(problem.names)):
            m = {"stroke": np.minimum(ev.margins["stroke_min"][:, c], ev.margins["stroke_max"][:, c]),
                 **{k: ev.margins[k][:, c] for k in ("pressure", "speed", "transmission")}}
            per_cyl.append({k: 100 * np.asarray(v, dtype=float) for k, v in m.items()})
        lo = min(-10.0, min(float(v.min()) for m in per_cyl for v in m.values()) - 5)
        fig = new_figure()
        axes = np.atleast_1d(fig.subplots(1, len(problem.names), sharey=True))
        smallest_all = []
        for ax, name, m in zip(axes, problem.names, per_cyl):
            smallest = min(m, key=lambda k: m[k].min())
            i = int(np.argmin(m[smallest]))
            state = _margin_state(m[smallest][i])
            smallest_all.append(f"{name} {smallest} {_percent(m[smallest][i])} % ({state})")
            for kind, colour in _MARGINS:
                thick = kind == smallest
                ax.plot(t, m[kind], c=colour, lw=2.8 if thick else 1.2, label="_")
            ax.plot(t[i], m[smallest][i], "o", ms=8, mfc="none", mec="C3", mew=1.6, label="_smallest")
            ax.axhspan(lo, 0.0, color="C3", alpha=0.08, label="violated" if ax is axes[0] else "_")
            ax.axhline(0.0, c="C3", lw=0.8)
            ax.set_title(f"{name}: {smallest} min {_percent(m[smallest][i])} %,\n{state}", fontsize=8)
            ax.set(xlabel="time [s]", xlim=(t[0], t[-1]), ylim=(lo, 105))
        axes[0].set_ylabel("margin [% of limit]")
        for kind, colour in _MARGINS:  # legend proxies: thin, whichever cylinder draws a kind thick
            axes[0].plot([], [], c=colour, lw=1.2, label=kind)
        axes[0].plot([], [], c="0.3", lw=2.8, label="smallest of the cylinder")
        fig.legend(loc="outside lower center", ncols=5)
        fig.suptitle(title(results, sweep_label(results, cid), f"cylinder constraint margins, {objective} optimum"))
        plots.append(Plot(f"cylinder_margins_{cid}", "Cylinder constraint margins",
                          f"Margins of each cylinder over the motion of case {cid} at the {objective} optimum, "
                          "in per cent of the limit: stroke (nearer of L_min / L_max, of the stroke), pressure "
                          "(of min(p_max, p_supply)), piston speed (of v_max), transmission angle (of its "
                          "minimum); thick: the smallest per cylinder; smallest: " + "; ".join(smallest_all), fig))
    return plots


_COLUMNS = {"peak_force": ("peak_force_N", "sum of peak cylinder forces [N]"),
            "peak_pressure": ("peak_pressure_MPa", "sum of peak chamber pressures [MPa]"),
            "energy": ("energy_J", "supply energy [J]")}


def mounting_front(results: Results) -> list[Plot]:
    """Per case: the epsilon-constraint front of the mounting, the optima, seed 000's geometry, catalogue trials."""
    plots = []
    for cid in results.ok_cases()["case_id"]:
        d = results.designs(cid)
        task = results.case_config(cid)["task"]
        front_cfg = task.get("pareto") or {}
        a, b = front_cfg.get("primary", "peak_force"), front_cfg.get("secondary", "energy")
        (xa, xlabel), (yb, ylabel) = _COLUMNS[a], _COLUMNS[b]
        if d.empty or "kind" not in d or not {xa, yb} <= set(d):
            continue
        ok = d[d["status"].isin(("optimal", "optimal_inaccurate", "reference"))]
        fig = new_figure()
        ax = fig.add_subplot()
        cat = ok[ok["kind"] == "catalogue"]
        if not cat.empty:
            ax.scatter(cat[xa], cat[yb], s=14, c="0.7", label="catalogue cylinders")
        front = ok[ok["kind"] == "front"].sort_values(xa)
        if not front.empty:
            ax.plot(front[xa], front[yb], c="C0", marker="o", ms=4, lw=1.0, label=f"ε-front {a} / {b}")
        for (_, row), marker in zip(ok[ok["kind"] == "optimum"].iterrows(), ("*", "D", "s", "^")):
            ax.scatter(row[xa], row[yb], marker=marker, s=110 if marker == "*" else 45, c="C3", edgecolors="k",
                       linewidths=0.5, zorder=5, label=f"{row['objective']} optimum")
        seed = ok[ok["kind"] == "seed_geometry"]
        if not seed.empty:
            ax.scatter(seed[xa], seed[yb], marker="X", s=70, c="k", zorder=5, label="seed 000 geometry")
        ax.set(xlabel=xlabel, ylabel=ylabel)
        ax.legend(loc="best")
        fig.suptitle(title(results, sweep_label(results, cid), f"mounting designs, {a} vs {b}"))
        plots.append(Plot(f"mounting_front_{cid}", "Mounting designs",
                          f"Mounting designs of case {cid} in the {a} / {b} plane: front, optima, seed 000's "
                          "geometry and the catalogue trials", fig))
    return plots
