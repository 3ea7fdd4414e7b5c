"""One object of a run: :func:`run_object` loads, analyzes, plans, scores (and, when the run
simulates, executes in MuJoCo) one mesh and gives its record and scored grasps document; the
same function runs on every executor."""

from __future__ import annotations

import os
import socket
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspy import __version__, _core
from graspy.benchrun.objects import file_stem
from graspy.hands import Hand

RECORD_SCHEMA = "graspy.bench.record"
#: The version of the three bench schemas: the record, the run (runs.py) and the comparison.
SCHEMA_VERSION = 1

#: Record keys that change from run to run of the same settings (left out of comparisons).
VOLATILE_KEYS = ("timings", "worker")
#: The quantiles a record gives of each score over the object's kept grasps.
QUANTILES = {"min": 0.0, "q25": 0.25, "median": 0.5, "q75": 0.75, "max": 1.0}


@dataclass(frozen=True)
class ObjectTask:
    """What a worker needs for one object (picklable, so it travels to Ray and Dask workers)."""

    name: str
    #: The path as found (what the record says).
    path: str
    #: The same file, absolute (what the worker reads, whatever its working directory).
    file: str
    sha256: str | None
    #: :func:`resolve_settings`'s dict.
    settings: dict[str, Any]
    settings_hash: str

    @property
    def key(self) -> str:
        return f"{self.sha256}:{self.settings_hash}"


@dataclass
class ObjectResult:
    """One object's record and, when it ran, its scored grasps document."""

    record: dict[str, Any]
    grasps: dict[str, Any] | None


def _summary(values: list[float]) -> dict[str, float] | None:
    if not values:
        return None
    a = np.asarray(values, dtype=float)
    q = np.quantile(a, list(QUANTILES.values()))
    out = {name: float(v) for name, v in zip(QUANTILES, q)}
    out["mean"] = float(a.mean())
    return out


def _hand_of(resolved: dict[str, Any]) -> Hand:
    return Hand._from_core(_core.Hand.from_dict(resolved["hand_definition"], resolved["hand"]))


def _base_record(task: ObjectTask) -> dict[str, Any]:
    return {
        "schema": RECORD_SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "graspy_version": __version__,
        "name": task.name,
        "path": task.path,
        "sha256": task.sha256,
        "settings_hash": task.settings_hash,
        "key": task.key,
        "seed": task.settings["seed"],
        "hand": task.settings["hand"],
        "status": "error",
        "error": None,
        "warnings": [],
        "mesh": None,
        "analysis": None,
        "grasps": None,
        "best": None,
        "best_epsilon": None,
        "scores": None,
        "simulation": None,
        "grasps_file": None,
        "timings": {},
        "worker": {"host": socket.gethostname(), "pid": os.getpid(), "thread": threading.current_thread().name},
        "settings": task.settings,
    }


#: The error families a record's `type` names: a missing file's `MeshFileNotFoundError` is
#: recorded as `MeshError`, as it was before the subclasses existed, so that runs compare.
_FAMILIES = ("GraspsFileError", "MeshError", "HandError", "InputError", "GraspyError")


def _error(stage: str, exc: BaseException) -> dict[str, str]:
    message = " ".join(str(exc).split()) or type(exc).__name__
    family = next((c.__name__ for c in type(exc).__mro__ if c.__name__ in _FAMILIES), type(exc).__name__)
    return {"stage": stage, "type": family, "message": message}


def run_object(task: ObjectTask) -> ObjectResult:
    """Loads, analyzes, plans and scores one mesh with the task's settings and seed.

    Never raises for a bad mesh or a failing stage: the record's ``status`` is then ``error`` and
    its ``error`` says which stage failed and why (``KeyboardInterrupt`` and other
    ``BaseException``s propagate). The seed is the run's, for every object, so a record is what
    ``graspy plan MESH --seed S`` (and ``graspy score``) would give for that mesh.
    """
    from graspy.analysis import analyze
    from graspy.grasps import GraspSet
    from graspy.mesh import load_mesh
    from graspy.plan import PlanOptions, plan
    from graspy.robustness import RobustnessOptions
    from graspy.score import ScoreOptions, score_grasps

    s = task.settings
    record = _base_record(task)
    timings: dict[str, float] = record["timings"]
    start = time.perf_counter()
    stage = "settings"
    clock = start

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[name] = now - clock
        clock = now

    try:
        hand = _hand_of(s)
        a = s["analysis"]
        analysis_kwargs = {
            k: a[k] for k in ("density", "hand_size", "hand_spread", "sos_ks", "top_reachable", "deformable", "deformation_allowed")
        }
        normal = (float(a["support_normal"][0]), float(a["support_normal"][1]), float(a["support_normal"][2]))
        stage = "load"
        clock = time.perf_counter()
        mesh = load_mesh(task.file, units=s["units"])
        lap("load")
        record["mesh"] = {"vertices": mesh.report.vertices, "faces": mesh.report.faces, "watertight": mesh.report.watertight}
        record["warnings"] = [{"code": w.code, "message": w.message} for w in mesh.warnings]
        stage = "analyze"
        analysis = analyze(mesh, hand=hand, support_normal=normal, **analysis_kwargs)
        lap("analyze")
        record["warnings"] = [{"code": w.code, "message": w.message} for w in analysis.warnings]
        record["analysis"] = {
            "shape_class": analysis.shape_class,
            "strategy": analysis.support.strategy,
            "mass": analysis.mass,
            "extents": [float(x) for x in analysis.extents],
            "mass_source": analysis.mass_source,
        }
        stage = "plan"
        p = s["plan"]
        options = PlanOptions(
            samples=p["samples"],
            rotations=p["rotations"],
            mu=p["mu"],
            cone_edges=p["cone_edges"],
            torsion=p["torsion"],
            seed=s["seed"],
            top=p["top"],
            torque_radius=p["torque_radius"],
            weights=dict(p["weights"]),
            analysis={**analysis_kwargs, "support_normal": list(normal)},
        )
        document = plan(mesh, hand=hand, options=options)
        lap("plan")
        stage = "score"
        sc = s["score"]
        scoring = document["scoring"]
        c = scoring["center"]
        robustness = RobustnessOptions(samples=sc["robustness_samples"], seed=s["seed"]) if sc["robustness_samples"] > 0 else None
        if document["grasps"]:
            # The planned grasps carry their contacts and normals, and the document its centre of
            # mass and torque radius: the mesh (and score's own analysis of it) is needed only for
            # the OWS and for robustness.
            needs_mesh = robustness is not None or sc["simox_samples"] > 0
            document = score_grasps(
                GraspSet(document=document, source=task.path),
                mesh if needs_mesh else None,
                ScoreOptions(
                    mu=scoring["mu"],
                    cone_edges=scoring["cone_edges"],
                    torsion=scoring["torsion"],
                    torque_radius=scoring["torque_radius"],
                    center=(float(c[0]), float(c[1]), float(c[2])),
                    linf=sc["linf"],
                    volume=sc["volume"],
                    hand=hand,
                    simox_samples=sc["simox_samples"],
                    seed=s["seed"],
                    robustness=robustness,
                ),
            )
            # The planner's scoring block (with its convention and seed) stays the document's.
            document["scoring"] = {**scoring, "seed": s["seed"]}
        lap("score")
        if s.get("simulate") is not None:
            stage = "simulate"
            document, record["simulation"] = _simulate_stage(document, mesh, hand, s, task.path)
            lap("simulate")
    except Exception as exc:  # noqa: BLE001 - a failing mesh is recorded, never fatal to the run
        record["error"] = _error(stage, exc)
        timings["total"] = time.perf_counter() - start
        return ObjectResult(record=record, grasps=None)

    grasps = document["grasps"]
    stats = document["planning"]["stats"]
    strategies: dict[str, int] = {}
    for g in grasps:
        strategies[g["strategy"]] = strategies.get(g["strategy"], 0) + 1
    record["status"] = "ok"
    record["grasps"] = {
        "count": len(grasps),
        "force_closure": sum(1 for g in grasps if g["scores"].get("force_closure")),
        "candidates": stats.get("candidates"),
        "feasible": stats.get("feasible"),
        # Feasible grasps plan left out as less likely than --min-hold to hold.
        "unlikely": stats.get("unlikely", 0),
        "strategies": dict(sorted(strategies.items())),
    }
    if grasps:
        top = grasps[0]["scores"]
        record["best"] = {
            "strategy": grasps[0]["strategy"],
            "score": top.get("score"),
            "epsilon": top.get("epsilon"),
            "force_closure": top.get("force_closure"),
            "volume": top.get("volume"),
            "p_hold": top.get("p_hold"),
        }
        record["best_epsilon"] = max(float(g["scores"].get("epsilon", 0.0)) for g in grasps)
    elif stats.get("unlikely"):
        record["warnings"].append(
            {
                "code": "no_likely_grasp",
                "message": f"none of the {stats['unlikely']} feasible grasps for hand '{s['hand']}' is likely to hold",
            }
        )
    else:
        record["warnings"].append(
            {"code": "no_feasible_grasp", "message": f"no feasible grasp for hand '{s['hand']}' among {stats.get('candidates')} candidates"}
        )
    keys = ["score", "epsilon"] + [k for k in ("volume", "epsilon_linf", "simox_quality") if grasps and k in grasps[0]["scores"]]
    scores: dict[str, Any] = {k: _summary([float(g["scores"][k]) for g in grasps if g["scores"].get(k) is not None]) for k in keys}
    if robustness is not None:
        scores["probability_force_closure"] = _summary(
            [float(g["scores"]["robustness"]["probability_force_closure"]) for g in grasps if g["scores"].get("robustness")]
        )
    record["scores"] = scores
    record["grasps_file"] = f"grasps/{file_stem(task.name)}.json"
    timings["total"] = time.perf_counter() - start
    return ObjectResult(record=record, grasps=document)


def _simulate_stage(
    document: dict[str, Any], mesh: Any, hand: Hand, s: dict[str, Any], source: str
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The kept grasps executed in MuJoCo (graspy simulate, one worker): the grasps document with
    a ``sim`` record per grasp and its ``simulation`` block, and the record's ``simulation``:
    held counts and reasons."""
    from graspy.grasps import GraspSet
    from graspy.simulate import REASONS, SimOptions, simulate_document

    sim = s["simulate"]
    if not document["grasps"]:
        # Nothing to simulate: no decomposition either.
        return document, {"simulated": 0, "held": 0, "held_share": None, "reasons": dict.fromkeys(REASONS, 0), "collision": None}
    protocol: dict[str, Any] = {
        k: tuple(v) if isinstance(v, list) else v for k, v in sim.items() if k not in ("mujoco_version", "grip_force")
    }
    options = SimOptions(
        mu=s["plan"]["mu"],
        density=s["analysis"]["density"],
        torsion=s["plan"]["torsion"],
        grip_force=sim["grip_force"],
        workers=1,
        **protocol,
    )
    simulated = simulate_document(GraspSet(document=document, source=source), mesh, hand, options)
    block = simulated["simulation"]
    counts = {
        "simulated": block["simulated"],
        "held": block["held"],
        "held_share": block["held"] / block["simulated"] if block["simulated"] else None,
        "reasons": dict(block["reasons"]),
        "collision": {"method": block["collision"]["method"], "parts": block["collision"]["parts"]},
    }
    return simulated, counts


def comparable(record: dict[str, Any]) -> dict[str, Any]:
    """The record without the keys that change between runs of the same settings (timings and
    where it ran): what two runs of the same set must agree on."""
    return {k: v for k, v in record.items() if k not in VOLATILE_KEYS}
