"""Rich tables for humans; the JSON records are the machine interface."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from rich import box
from rich.console import Console
from rich.table import Table

from graspy.analysis import Analysis
from graspy.hands import Hand


def _vec(v: Sequence[float] | np.ndarray, digits: int = 4) -> str:
    # Rounding noise (1e-16 where a unit vector has a zero) would hide the shape of the vector.
    values = [0.0 if abs(x) < 1e-12 else x + 0.0 for x in np.asarray(v, dtype=float).ravel()]
    return "[" + ", ".join(f"{x:.{digits}g}" for x in values) + "]"


def _m(x: float) -> str:
    return f"{x:.4g} m"


def print_analysis(console: Console, a: Analysis) -> None:
    table = Table(title=f"graspy analyze: {a.source}", show_header=True, header_style="bold")
    table.add_column("property")
    table.add_column("value", overflow="fold")

    def section(name: str) -> None:
        table.add_row(f"[bold cyan]{name}[/]", "")

    section("mass properties" + ("" if a.mass_source == "mesh" else " (convex hull: mesh is open)"))
    table.add_row("volume", f"{a.volume:.6g} m^3")
    table.add_row("mass", f"{a.mass:.6g} kg (density {a.density:g} kg/m^3)")
    table.add_row("center of mass", _vec(a.center_of_mass) + " m")
    table.add_row("inertia about COM", "\n".join(_vec(row) for row in a.inertia) + " kg m^2")
    section("principal frame")
    for name, axis, extent in zip(("a", "b", "c"), a.principal_axes, a.extents):
        table.add_row(f"axis {name}", f"{_vec(axis, 3)}  extent {extent:.4g} m")
    table.add_row("watertight", "yes" if a.watertight else "no")
    section("CIP (seed 000)")
    table.add_row("SOS / AOS", f"{a.sos:.4f} / {a.aos:.4f}  (H = {a.cip.hand_size:g} m, k_s = {a.cip.sos_ks:g})")
    table.add_row("shape class", a.shape_class)
    g = a.grip
    grip = f"{g.kind}: {g.rule}; width {g.width:.4g} m" + ("" if g.fits_hand else " (wider than the hand)")
    if g.kind == "tripod":
        grip += f"; opening angle {g.opening_angle:.3f} rad (D = {g.diameter:.4g} m)"
    table.add_row("grip", grip)
    table.add_row("approach", f"from {g.approach_from} {_vec(g.approach, 3)}")
    table.add_row("via-posture", f"{g.via_posture.distance:.4g} m back, palm at {_vec(g.via_posture.position)} m")
    s = a.support
    section("support (seed 004)")
    table.add_row("height / spread", f"{s.height:.4g} m / {s.spread:.4g} m")
    table.add_row(
        "flat / 2-D",
        f"{'yes' if s.flat else 'no'} / {'yes' if s.two_dimensional else 'no'}  (eps1 {s.eps1:g}, eps2 {s.eps2:g} m)",
    )
    table.add_row("directly graspable", f"{'yes' if s.directly_graspable else 'no'} (hand spread {s.hand_spread:g} m)")
    table.add_row("non-convex with surface", f"{'yes' if s.non_convex_with_surface else 'no'} ({s.non_convexity:.3f})")
    table.add_row("strategy", f"[bold]{s.strategy}[/] ({s.reason})")
    m = a.mesh
    section("mesh")
    table.add_row("vertices / faces", f"{m.vertices} / {m.faces} (read {m.input_vertices} / {m.input_faces})")
    table.add_row("bodies", str(m.bodies))
    console.print(table)


def print_hands(console: Console, hands: list[Hand]) -> None:
    table = Table(title="graspy hands", header_style="bold")
    for column in ("name", "kind", "max opening", "finger length", "eps1 / eps2", "description"):
        table.add_column(column)
    for h in hands:
        table.add_row(
            h.name,
            h.kind,
            _m(h.max_opening),
            _m(h.finger_length),
            f"{h.flat_height_min:g} / {h.flat_height_max:g} m",
            h.description,
        )
    console.print(table)


def print_scores(console: Console, scored: dict[str, Any], top: int) -> None:
    grasps = scored["grasps"]
    # plan's ranking score where the grasps have poses (the hand closed at them), else epsilon.
    has_score = any("score" in g["scores"] for g in grasps)
    key = "score" if has_score else "epsilon"
    order = sorted(range(len(grasps)), key=lambda i: -grasps[i]["scores"].get(key, float("-inf") if has_score else 0.0))
    shown = order if top <= 0 else order[:top]
    fc = sum(1 for g in grasps if g["scores"].get("force_closure"))
    title = f"graspy score: {len(grasps)} grasps, {fc} in force closure"
    if len(shown) < len(grasps):
        title += f" (best {len(shown)} by {key})"
    table = Table(title=title, header_style="bold")
    has_simox = any("simox_quality" in g["scores"] for g in grasps)
    has_robust = any("robustness" in g["scores"] for g in grasps)
    # The volume is computed when asked for (score --metrics ...,volume).
    has_volume = any("volume" in g["scores"] for g in grasps)
    columns = ["#", "contacts", "FC", "epsilon", *(["volume"] if has_volume else []), "COM dist m", "align rad"]
    if has_score:
        columns[3:3] = ["score", "pad", "depth m"]
    if has_simox:
        columns.append("simox")
    if has_robust:
        columns += ["E[epsilon]", "P(FC)", "mean drop %"]
    for column in columns:
        table.add_column(column, justify="right")

    def fmt(x: Any, digits: int = 4) -> str:
        return "-" if x is None else f"{x:.{digits}g}"

    for i in shown:
        s = grasps[i]["scores"]
        row = [
            str(i),
            str(len(grasps[i].get("contacts", []))),
            "yes" if s.get("force_closure") else ("missed" if s.get("contacts_found") is False else "no"),
            *([fmt(s.get("score")), fmt(s.get("pad_offset"), 3), fmt(s.get("depth"), 3)] if has_score else []),
            fmt(s.get("epsilon")),
            *([fmt(s.get("volume"))] if has_volume else []),
            fmt(s.get("com_distance"), 3),
            fmt(s.get("axis_alignment"), 3),
        ]
        if has_simox:
            row.append(fmt(s.get("simox_quality")))
        if has_robust:
            r = s.get("robustness") or {}
            drop = r.get("mean_quality_drop_percent")
            row += [fmt(r.get("expected_epsilon")), fmt(r.get("probability_force_closure"), 3), "-" if drop is None else f"{drop:.1f}"]
        table.add_row(*row)
    console.print(table)


def print_plan(console: Console, document: dict[str, Any]) -> None:
    grasps = document["grasps"]
    stats = document.get("planning", {}).get("stats", {})
    obj = document.get("object", {})
    title = (
        f"graspy plan: {obj.get('mesh', '')} with {document.get('gripper', '')}: "
        f"{stats.get('feasible', len(grasps))} feasible of {stats.get('candidates', '?')} candidates, best {len(grasps)}"
    )
    has_hold = any(g["scores"].get("p_hold") is not None for g in grasps)
    table = Table(title=title, header_style="bold")
    has_robust = any("robustness" in g["scores"] for g in grasps)
    columns = (
        ["#", "strategy", "score"] + (["P hold"] if has_hold else []) + ["FC", "epsilon", "width m", "approach", "COM dist m", "margin"]
    )
    if has_robust:
        columns += ["P(FC)"]
    for column in columns:
        table.add_column(column, justify="left" if column == "strategy" else "right")
    for i, g in enumerate(grasps):
        s = g["scores"]
        row = [
            str(i),
            g["strategy"],
            f"{s['score']:.3f}",
            *([("-" if s.get("p_hold") is None else f"{s['p_hold']:.2f}")] if has_hold else []),
            "yes" if s["force_closure"] else "no",
            f"{s['epsilon']:.4g}",
            f"{g['width']:.4f}",
            _vec(g["approach_axis"], 2),
            f"{s['com_distance']:.3f}",
            f"{s['margin']:.2f}",
        ]
        if has_robust:
            r = s.get("robustness") or {}
            p = r.get("probability_force_closure")
            row.append("-" if p is None else f"{p:.2f}")
        table.add_row(*row)
    console.print(table)
    notes = (
        f"rejected: {stats.get('collides_object', 0)} hit the object, {stats.get('collides_support', 0)} the support, "
        f"{stats.get('from_below', 0)} from below, {stats.get('too_wide', 0)} too wide, {stats.get('missed', 0)} closed on nothing"
    )
    if stats.get("unlikely"):
        notes += f"; left out: {stats['unlikely']} unlikely to hold"
    if stats.get("repeats"):
        notes += f"; collapsed: {stats['repeats']} repeats"
    console.print(notes, markup=False)


def print_cops(console: Console, document: dict[str, Any]) -> None:
    setup = document["cops"]
    obj = document["object"]
    title = (
        f"graspy cops: {obj.get('mesh') or obj.get('contour')}: {setup['points']} points, NGA {setup['nga_deg']:g} deg, "
        f"mass {setup['mass']:.4g} kg, rules {','.join(setup['rules'])}"
    )
    table = Table(
        title=title,
        header_style="bold",
        caption="thumb, index: contour points counter-clockwise from O; gamma, alpha rad; tau kg m; lambda m",
    )
    for column in ["#", "thumb", "index", "penalty", "gamma", "alpha", "tau", "lambda", "q %"]:
        table.add_column(column, justify="right", no_wrap=True)
    for g in document["grasps"]:
        c = g["cops"]
        table.add_row(
            str(c["rank"]),
            str(c["thumb_index"]),
            str(c["finger_index"]),
            f"{c['penalty']:.4g}",
            f"{c['gamma']:.3f}",
            f"{c['alpha']:+.3f}",
            f"{c['tau']:.3g}",
            f"{c['lambda']:.3f}",
            f"{c['quality_index']:.2f}",
        )
    console.print(table)
    observed = document.get("observed")
    if observed:
        rows = observed["grasps"]
        console.print(f"observed grasps: {len(rows)}, mean quality index q = {observed['mean_quality_index']:.2f} %", markup=False)


def print_planar(console: Console, document: dict[str, Any]) -> None:
    planner = document["planner"]
    obj = document["object"]
    title = (
        f"graspy plan --planar: {obj.get('mesh') or obj.get('contour')} with {document.get('gripper')}: "
        f"{planner['feasible']} feasible of {planner['candidates']} poses, ranked by {planner['rank']}"
    )
    table = Table(
        title=title,
        header_style="bold",
        box=box.SIMPLE_HEAD,
        padding=(0, 1, 0, 0),
        pad_edge=False,
        caption="angle, spread in deg; q1..q9: seed 002 features (0 best, about 1 a middle grasp)",
    )
    has_model = any("reliability" in g for g in document["grasps"])
    columns = ["#", "angle", "spread"] + [f"q{k}" for k in range(1, 10)] + ["sum"]
    if has_model:
        columns += ["class", "P(A)"]
    for column in columns:
        table.add_column(column, justify="right", no_wrap=True, min_width=len(column))
    for g in document["grasps"]:
        p = g["planar"]
        row = [str(p["rank"]), f"{math.degrees(p['pose']['angle']):.0f}", f"{math.degrees(p['pose']['spread']):.0f}"]
        row += [f"{p['features'][f'q{k}']:.1f}" for k in range(1, 10)] + [f"{p['feature_sum']:.1f}"]
        if has_model:
            r = g.get("reliability", {})
            row += [r.get("class", "-"), f"{r.get('posterior', {}).get('A', 0.0):.2f}"]
        table.add_row(*row)
    console.print(table)


def print_validation(console: Console, v: dict[str, Any]) -> None:
    classes = v["confusion"]["classes"]
    console.print(
        f"graspy validate: {v['experience']}: {v['samples']} grasps of {v['configurations']} configurations, "
        f"K = {v['k']}, T = {v['t']:g} (leave-one-out error {v['loo_error']:.3f}, table {v['k_t_table']})",
        markup=False,
    )
    counts = Table(title="classes (seed 002 Table 1)", header_style="bold")
    for c in classes:
        counts.add_column(c, justify="right")
    counts.add_row(*[f"{v['class_counts'][c]} ({100 * v['priors'][c]:.1f}%)" for c in classes])
    console.print(counts)
    errors = Table(title="leave-one-grasp-out error (Table 3/4)", header_style="bold")
    for name in v["leave_one_grasp_out"]["error"]:
        errors.add_column(f"criterion {name}", justify="right")
    errors.add_row(*[f"{e:.3f}" for e in v["leave_one_grasp_out"]["error"].values()])
    console.print(errors)
    types = Table(title=f"error types under {v['error_types']['table']} (Table 5)", header_style="bold")
    for column in ["type", "random", "knn"]:
        types.add_column(column, justify="right")
    for t, (r, k) in enumerate(zip(v["error_types"]["random"], v["error_types"]["knn"])):
        types.add_row(str(t), f"{100 * r:.1f}%", f"{100 * k:.1f}%")
    console.print(types)
    confusion = Table(title="predicted (rows) against real (columns) (Table 6)", header_style="bold")
    confusion.add_column("")
    for c in classes:
        confusion.add_column(c, justify="right")
    for c, row in zip(classes, v["confusion"]["fractions"]):
        confusion.add_row(c, *[f"{100 * x:.1f}%" for x in row])
    console.print(confusion)
    curve = v["size_sensitivity"]
    sizes = Table(title=f"error against training-set size ({curve['repeats']} repeats, seed {curve['seed']}; Fig. 9)", header_style="bold")
    sizes.add_column("size", justify="right")
    for name in curve["error"]:
        sizes.add_column(f"criterion {name}", justify="right")
    for i, n in enumerate(curve["sizes"]):
        sizes.add_row(str(n), *[f"{e['mean'][i]:.3f} +- {e['std'][i]:.3f}" for e in curve["error"].values()])
    console.print(sizes)


def print_path(console: Console, record: dict[str, Any]) -> None:
    b = record["bezier"]
    console.print(
        f"graspy path: {len(record['waypoints'])} waypoints through {record['map']} "
        f"({record['blocked_cells']} cells blocked); Bezier length {b['length']:.3f} m, "
        f"fit rms {b['rms_error'] * 1000:.1f} mm, duration {record['duration']:.2f} s at {record['speed']:g} m/s",
        markup=False,
    )
    table = Table(title="control points (shoulder frame, m)", header_style="bold")
    for column in ["c", "x", "y", "z"]:
        table.add_column(column, justify="right")
    for k, c in enumerate(b["control_points"]):
        table.add_row(str(k), *[f"{v:.4f}" for v in c])
    console.print(table)


def print_corrections(console: Console, result: dict[str, Any]) -> None:
    table = Table(
        title=f"graspy correct: {result['object']} with {result['hand']}: {result['outcome']}",
        header_style="bold",
        box=box.SIMPLE_HEAD,
        padding=(0, 1, 0, 0),
        pad_edge=False,
        caption="e: finger extensions (thumb, 2, 3), mm; alpha deg, z mm (eqs. 6.12, 6.13); "
        "left: the object's pose error still in the hand frame (x is off the grasping axis)",
    )
    for column in ["#", "e1", "e2", "e3", "alpha", "z", "corrected", "left x", "left y", "left deg"]:
        table.add_column(column, justify="right", no_wrap=True, min_width=len(column))
    for k, step in enumerate(result["steps"]):
        e = step["extensions"]
        o = step["object_in_hand"]
        table.add_row(
            str(k),
            *[f"{1000 * v:.1f}" for v in e],
            f"{math.degrees(step['alpha']):.2f}",
            f"{1000 * step['z']:.1f}",
            "yes" if step["corrected"] else "no",
            f"{1000 * o['x']:.1f}",
            f"{1000 * o['y']:.1f}",
            f"{math.degrees(o['angle']):.2f}",
        )
    console.print(table)
    if result["missed_finger"] is not None:
        console.print(f"finger {result['missed_finger'] + 1} closed on nothing", markup=False)


def print_detections(console: Console, record: dict[str, Any]) -> None:
    table = Table(
        title=f"graspy detect: {record['mesh']} ({record['mode']}), confidence {record['confidence']:.2f}, threshold {record['threshold']:g}",
        header_style="bold",
        box=box.SIMPLE_HEAD,
        padding=(0, 1, 0, 0),
        pad_edge=False,
        caption="position m, quaternion x y z w: T_world_object",
    )
    for column in ["#", "score", "response", "x", "y", "z", "qx", "qy", "qz", "qw"]:
        table.add_column(column, justify="right", no_wrap=True, min_width=len(column))
    for k, d in enumerate(record["detections"]):
        table.add_row(
            str(k), f"{d['score']:.1f}", f"{d['response']:.3f}", *[f"{v:.4f}" for v in d["position"]], *[f"{v:.3f}" for v in d["quat_xyzw"]]
        )
    console.print(table)
