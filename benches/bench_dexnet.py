"""Benchmark: graspy's epsilon against Dex-Net's own `PointGraspMetrics3D.ferrari_canny_L1`, run
from the copy of Dex-Net that ships inside the PyPI package graspnetAPI, on the same seeded random
grasps as benches/bench_quality.py. Run: python benches/bench_dexnet.py [--venv /tmp/dexnet-venv]

Dex-Net runs in a THROWAWAY virtual environment outside the repository (created or reused at
--venv); nothing from it is a graspy dependency. `pip install graspnetAPI` cannot succeed on
Python 3.11 (it pins numpy==1.20.3, which has no 3.11 wheel, and its opencv-python build fails),
so the script installs graspnetAPI with --no-deps plus the modules that its `dexnet.grasping`
package really imports (numpy<2, scipy, cvxopt, pyhull, matplotlib, ipython, trimesh,
scikit-learn, scikit-image, autolab_core), and imports `graspnetAPI.utils.dexnet.grasping`
without running graspnetAPI/__init__.py (which needs open3d and more). numpy must be < 2: pyhull
writes its input to qhull with repr(), and numpy 2's repr of a float64 is "np.float64(...)",
which qhull cannot parse, so every hull comes back empty and Dex-Net returns 0 for every grasp.

Dex-Net's conventions, set explicitly: num_cone_faces=8, friction_coef=0.5, soft_fingers off,
torque_scaling = 1/r (r = 0.06 m), centre of mass at the origin, no approach direction (so
normal_force_magnitude = 1 and no slip check), wrench_norm_thresh 1e-3, wrench_regularizer 1e-10.
Each timed Dex-Net call is the whole `grasp_quality` path: Contact3D construction (its normal
read from a stub SDF that returns the given outward normal), friction cones (with Dex-Net's
tangent frame), torques, grasp matrix, pyhull hull and cvxopt QPs.

graspy is given Dex-Net's tangent frame (t1 from `Contact3D.tangents()`, saved by the worker) so
the pyramids are identical; Dex-Net's grasp matrix is also compared column by column with
graspy's `primitive_wrenches`. graspy is timed in a fresh process with RAYON_NUM_THREADS=1.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

MU = 0.5
EDGES = 8
RADIUS = 0.06

# The modules graspnetAPI/utils/dexnet/grasping imports (quality.py, contacts.py, grasp.py,
# graspable_object.py, meshpy/*), found by reading them; numpy < 2 for pyhull (see above).
DEXNET_DEPS = [
    "numpy<2", "scipy", "cvxopt", "pyhull", "matplotlib", "ipython", "trimesh",
    "scikit-learn", "scikit-image", "autolab_core",
]


def grasps(n: int, contacts: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Copied from benches/bench_quality.py: contacts on a 5 cm sphere, inward normals + noise."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, contacts, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=2, keepdims=True)
    nrm = -p / np.linalg.norm(p, axis=2, keepdims=True) + 0.35 * rng.normal(size=(n, contacts, 3))
    nrm /= np.linalg.norm(nrm, axis=2, keepdims=True)
    return p, nrm


def dexnet_tangents(n_in: np.ndarray, max_samples: int = 1000) -> np.ndarray:
    """Dex-Net's `Contact3D.tangents()` t1 for inward normals n_in (M, 3), reimplemented.

    SVD of the 3x1 normal: U[:,1], U[:,2] span the tangent plane (y flipped for a right-handed
    frame); t1 is then rotated in that plane to maximise its x component over a 1000-step grid
    (theta accumulated by repeated addition, strict '>' from 0, so the first maximum wins and
    theta = 0 when no candidate has a positive x component). Only used for the large timing batch:
    the comparison uses the tangents Dex-Net itself computed, because another LAPACK build may
    return a different (equally valid) null-space basis from the SVD.
    """
    out = np.empty_like(n_in)
    thetas = np.empty(max_samples)
    theta, d_theta = 0.0, 2 * np.pi / float(max_samples)
    for i in range(max_samples):
        thetas[i] = theta
        theta = theta + d_theta
    cos_t, sin_t = np.cos(thetas), np.sin(thetas)
    for i, d in enumerate(n_in):
        direction = d.reshape(3, 1)
        u, _, _ = np.linalg.svd(direction)
        x, y = u[:, 1], u[:, 2]
        if np.cross(x, y).dot(direction) < 0:
            y = -y
        scores = cos_t * x[0] + sin_t * y[0]
        best = int(np.argmax(scores))
        max_theta = thetas[best] if scores[best] > 0 else 0.0
        out[i] = np.cos(max_theta) * x + np.sin(max_theta) * y
    return out


# ----------------------------------------------------------------------------------------------
# Dex-Net side: runs with the throwaway venv's python (`--dexnet-worker IN OUT`).

PROBE = r"""
import importlib.util, os, sys, types
spec = importlib.util.find_spec("graspnetAPI")
assert spec is not None, "graspnetAPI is not installed"
root = os.path.dirname(spec.origin)
for name, path in [("graspnetAPI", root), ("graspnetAPI.utils", os.path.join(root, "utils"))]:
    m = types.ModuleType(name); m.__path__ = [path]; sys.modules[name] = m
import matplotlib; matplotlib.use("Agg")
from graspnetAPI.utils.dexnet.grasping import quality
import numpy as np, pyhull.convex_hull as cvh
h = cvh.ConvexHull(np.random.default_rng(0).normal(size=(30, 6)))
assert len(h.vertices) > 0, "pyhull returned an empty hull for 30 random 6-D points (numpy >= 2?)"
import cvxopt, scipy
from importlib.metadata import version
print("graspnetAPI", version("graspnetAPI"), "numpy", np.__version__, "scipy", scipy.__version__,
      "cvxopt", cvxopt.__version__, "pyhull", version("pyhull"), "python", sys.version.split()[0])
"""


def _import_dexnet():
    """Imports graspnetAPI's dexnet.grasping without graspnetAPI/__init__.py (open3d, cv2, ...)."""
    import importlib.util
    import types

    spec = importlib.util.find_spec("graspnetAPI")
    root = os.path.dirname(spec.origin)
    for name, path in [("graspnetAPI", root), ("graspnetAPI.utils", os.path.join(root, "utils"))]:
        mod = types.ModuleType(name)
        mod.__path__ = [path]
        sys.modules[name] = mod
    import matplotlib

    matplotlib.use("Agg")
    from graspnetAPI.utils.dexnet.grasping import contacts, grasp, grasp_quality_config, graspable_object, quality

    return quality, contacts, grasp, graspable_object, grasp_quality_config


def fcl1_facets(PGM, G: np.ndarray, reg: float) -> float:
    """ferrari_canny_L1's per-facet loop on G (its last step) with regulariser `reg`."""
    import pyhull.convex_hull as cvh

    best = sys.float_info.max
    for v in cvh.ConvexHull(G.T).vertices:
        if np.max(np.array(v)) < G.shape[1]:
            best = min(best, PGM.min_norm_vector_in_facet(G[:, v], wrench_regularizer=reg)[0])
    return best


def dexnet_worker(inp: str, outp: str, diagnose: bool = True) -> None:
    import logging

    logging.disable(logging.CRITICAL)  # "Zero not in interior of convex hull" etc.
    quality, contacts, grasp_mod, graspable_object, gqc = _import_dexnet()
    import cvxopt as cvx
    import pyhull.convex_hull as cvh

    PGM = quality.PointGraspMetrics3D
    data = np.load(inp)
    params = gqc.QuasiStaticGraspQualityConfig({
        "quality_method": "ferrari_canny_L1", "friction_coef": MU, "num_cone_faces": EDGES,
        "soft_fingers": False, "quality_type": "quasi_static", "check_approach": False,
        "all_contacts_required": True, "torque_scaling": 1.0 / RADIUS,
        "wrench_norm_thresh": 1e-3, "wrench_regularizer": 1e-10,
    })

    class StubSdf:
        """Just enough of Sdf3D for Contact3D: identity grid transform, every point on the
        surface, and the given outward normal at each contact point."""

        def __init__(self):
            self.normals: dict[bytes, np.ndarray] = {}

        def transform_pt_obj_to_grid(self, p, direction=False):
            return p

        def transform_pt_grid_to_obj(self, p, direction=False):
            return p

        def on_surface(self, p):
            return True, 0.0

        def surface_normal(self, p):
            return self.normals[np.asarray(p).tobytes()]

    class StubMesh:
        center_of_mass = np.zeros(3)

    sdf = StubSdf()
    obj = graspable_object.GraspableObject3D.__new__(graspable_object.GraspableObject3D)
    obj.sdf_, obj.mesh_ = sdf, StubMesh()
    the_grasp = grasp_mod.ParallelJawPtGrasp3D.__new__(grasp_mod.ParallelJawPtGrasp3D)

    out = {}
    for key in [k[:-2] for k in data.files if k.endswith("_p")]:
        p_all, n_all = data[key + "_p"], data[key + "_n"]
        n, c, _ = p_all.shape
        eps = np.zeros(n)
        secs = np.zeros(n)
        fcl1_secs = np.zeros(n)
        t1 = np.zeros((n, c, 3))
        gmat = np.zeros((n, 6, c * EDGES))
        facets = np.zeros(n, dtype=np.int64)
        min_norm = np.zeros(n)
        nonzero = np.zeros(n, dtype=np.int64)
        tight_reg, tight_noreg, default_noreg = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
        for i in range(n):
            sdf.normals = {p_all[i, j].tobytes(): -n_all[i, j] for j in range(c)}  # outward
            t = time.perf_counter()
            cs = [contacts.Contact3D(obj, p_all[i, j].copy(), in_direction=None) for j in range(c)]
            q = PGM.grasp_quality(the_grasp, obj, params, contacts=cs)
            secs[i] = time.perf_counter() - t
            eps[i] = q
            # Diagnostics, outside the timed region: Dex-Net's own tangent t1 and grasp matrix,
            # the hull size and the all-columns QP that gates epsilon.
            forces, torques = [], []
            for j, ct in enumerate(cs):
                _, t1[i, j], _ = ct.tangents()
                ok, f, _ = ct.friction_cone(EDGES, MU)
                _, tq = ct.torques(f)
                forces.append(f)
                torques.append(tq)
            G = PGM.grasp_matrix(np.hstack(forces), np.hstack(torques), None, False, params=params)
            gmat[i] = G
            facets[i] = len(cvh.ConvexHull(G.T).vertices)
            mn, v = PGM.min_norm_vector_in_facet(G, wrench_regularizer=1e-10)
            min_norm[i], nonzero[i] = mn, int(np.sum(v > 1e-4))
            t = time.perf_counter()
            PGM.ferrari_canny_L1(np.hstack(forces), np.hstack(torques), None, False, params=params)
            fcl1_secs[i] = time.perf_counter() - t
            if diagnose and q > 0:
                # Where does a difference come from? Re-run the same metric with cvxopt's
                # tolerances tightened (defaults abstol 1e-7, reltol 1e-6, feastol 1e-7) and
                # with and without the 1e-10 regulariser.
                saved = dict(cvx.solvers.options)
                for col, reg in ((default_noreg, 0.0), (tight_reg, 1e-10), (tight_noreg, 0.0)):
                    if col is tight_reg:
                        cvx.solvers.options.update({"abstol": 1e-13, "reltol": 1e-13, "feastol": 1e-13, "maxiters": 200})
                    try:
                        col[i] = fcl1_facets(PGM, G, reg)
                    except Exception as e:  # cvxopt may stop on a singular KKT system
                        print(f"  tight QP failed: {e}", file=sys.stderr)
                        col[i] = np.nan
                cvx.solvers.options.clear()
                cvx.solvers.options.update(saved)
            print(f"  dexnet {key} {i + 1}/{n}: eps {q:.6g}, {secs[i] * 1e3:.1f} ms, {facets[i]} facets",
                  file=sys.stderr, flush=True)
        out.update({key + "_eps": eps, key + "_secs": secs, key + "_fcl1_secs": fcl1_secs,
                    key + "_t1": t1, key + "_G": gmat, key + "_facets": facets,
                    key + "_min_norm": min_norm, key + "_nonzero": nonzero,
                    key + "_tight_reg": tight_reg, key + "_tight_noreg": tight_noreg,
                    key + "_default_noreg": default_noreg})
    np.savez(outp, **out)


# ----------------------------------------------------------------------------------------------
# The throwaway venv.

def _run(cmd: list[str], timeout: float, log) -> subprocess.CompletedProcess:
    print("$ " + " ".join(cmd), file=log, flush=True)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    log.write(proc.stdout[-20000:])
    log.write(proc.stderr[-20000:])
    log.flush()
    return proc


def ensure_venv(venv: Path) -> tuple[bool, str]:
    """Creates/reuses the throwaway venv with Dex-Net runnable. Returns (ok, message)."""
    py = venv / "bin" / "python"
    log_path = venv.parent / (venv.name + "-install.log")
    if py.exists():
        probe = subprocess.run([str(py), "-c", PROBE], capture_output=True, text=True, timeout=300)
        if probe.returncode == 0:
            return True, probe.stdout.strip() + f" (reused {venv})"
    with open(log_path, "a") as log:
        if not py.exists():
            print(f"creating the throwaway venv {venv} (log: {log_path}) ...", flush=True)
            proc = _run([sys.executable, "-m", "venv", str(venv)], 300, log)
            if proc.returncode != 0:
                return False, f"could not create a venv at {venv}: {proc.stderr.strip()[-500:]}"
            _run([str(py), "-m", "pip", "install", "-q", "--upgrade", "pip"], 300, log)
            # The documented route first, so that its failure is on record.
            try:
                proc = _run([str(py), "-m", "pip", "install", "graspnetAPI"], 300, log)
                full = proc.returncode == 0
                why = [l for l in (proc.stdout + proc.stderr).splitlines() if "ERROR" in l][-3:]
            except subprocess.TimeoutExpired:
                full, why = False, ["timed out after 300 s"]
            print("pip install graspnetAPI: " + ("ok" if full else "FAILED: " + " | ".join(why)[-600:]), flush=True)
        print("installing graspnetAPI --no-deps and dexnet.grasping's real imports: " + " ".join(DEXNET_DEPS), flush=True)
        try:
            proc = _run([str(py), "-m", "pip", "install", *DEXNET_DEPS], 900, log)
            if proc.returncode != 0:
                return False, "pip could not install Dex-Net's dependencies: " + proc.stderr.strip()[-800:]
            proc = _run([str(py), "-m", "pip", "install", "--no-deps", "graspnetAPI"], 300, log)
            if proc.returncode != 0:
                return False, "pip install --no-deps graspnetAPI failed: " + proc.stderr.strip()[-800:]
        except subprocess.TimeoutExpired as e:
            return False, f"pip timed out: {e}"
    probe = subprocess.run([str(py), "-c", PROBE], capture_output=True, text=True, timeout=300)
    if probe.returncode != 0:
        return False, "Dex-Net's quality module does not import or run: " + probe.stderr.strip()[-1500:]
    return True, probe.stdout.strip() + f" (installed in {venv})"


# ----------------------------------------------------------------------------------------------
# graspy timing child (RAYON_NUM_THREADS=1 takes effect only in a fresh process).

def graspy_child(inp: str, outp: str) -> None:
    from graspy.quality import evaluate

    data = np.load(inp)
    reps = int(data["reps"])
    out = {}
    kw = dict(center=np.zeros(3), torque_radius=RADIUS, mu=MU, cone_edges=EDGES, volume=False)
    for key in [k[:-2] for k in data.files if k.endswith("_p")]:
        p, n, t = data[key + "_p"], data[key + "_n"], data[key + "_t"]
        evaluate(p[:10], n[:10], tangents=t[:10], **kw)  # warm-up
        per = np.zeros(len(p))
        for i in range(len(p)):  # each grasp alone, repeated `reps` times in one batch
            pr, nr, tr = (np.repeat(a[i : i + 1], reps, axis=0) for a in (p, n, t))
            best = np.inf
            for _ in range(3):
                s = time.perf_counter()
                evaluate(pr, nr, tangents=tr, **kw)
                best = min(best, time.perf_counter() - s)
            per[i] = best / reps
        s = time.perf_counter()
        evaluate(p, n, tangents=t, **kw)
        out[key + "_per_grasp"] = per
        out[key + "_batch_once"] = np.array(time.perf_counter() - s)
    for key in [k[:-5] for k in data.files if k.endswith("_bigp")]:
        p, n, t = data[key + "_bigp"], data[key + "_bign"], data[key + "_bigt"]
        s = time.perf_counter()
        r = evaluate(p, n, tangents=t, **kw)
        out[key + "_big_seconds"] = np.array(time.perf_counter() - s)
        out[key + "_big_fc"] = np.array(r.force_closure.mean())
    np.savez(outp, **out)


# ----------------------------------------------------------------------------------------------

def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--venv", type=Path, default=Path("/tmp/dexnet-venv"), help="throwaway venv for Dex-Net")
    ap.add_argument("--three", type=int, default=30, help="first N random 3-contact grasps (unselected)")
    ap.add_argument("--fc", type=int, default=30, help="further 3-contact grasps taken only if in force closure")
    ap.add_argument("--two", type=int, default=20, help="random 2-contact grasps")
    ap.add_argument("--four", type=int, default=6, help="random 4-contact grasps in force closure")
    ap.add_argument("--reps", type=int, default=300, help="graspy: each grasp repeated this often to time it")
    ap.add_argument("--batch", type=int, default=20_000, help="graspy: large 3-contact batch, 1 thread")
    ap.add_argument("--dexnet-worker", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--graspy-child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.dexnet_worker:
        dexnet_worker(*args.dexnet_worker)
        return
    if args.graspy_child:
        graspy_child(*args.graspy_child)
        return

    start = time.perf_counter()
    venv = args.venv.resolve()
    repo = Path(__file__).resolve().parent.parent
    if venv == repo or repo in venv.parents:
        sys.exit("--venv must be outside the repository")
    ok, msg = ensure_venv(venv)
    if not ok:
        print("DEX-NET COULD NOT BE RUN; no comparison made.\n" + msg)
        sys.exit(0)
    print("Dex-Net environment: " + msg)

    from graspy.quality import evaluate, primitive_wrenches

    kw = dict(center=np.zeros(3), torque_radius=RADIUS, mu=MU, cone_edges=EDGES, volume=False)

    # The subsample. 3 contacts: the first --three grasps of bench_quality's seed (1003), then
    # later grasps of the same stream that graspy (with Dex-Net's tangent frame, reimplemented)
    # finds in force closure, for enough non-zero epsilons to compare. 4 contacts: FC ones only.
    sets = {}
    p3, n3 = grasps(max(2000, args.batch), 3, 1003)
    fc3 = evaluate(p3[:2000], n3[:2000], tangents=dexnet_tangents(n3[:2000].reshape(-1, 3)).reshape(-1, 3, 3), **kw).force_closure
    extra = [i for i in range(args.three, 2000) if fc3[i]][: args.fc]
    idx3 = list(range(args.three)) + extra
    sets["three"] = (p3[idx3], n3[idx3])
    if args.two:
        sets["two"] = grasps(args.two, 2, 1002)
    if args.four:
        p4, n4 = grasps(500, 4, 1004)
        fc4 = evaluate(p4, n4, tangents=dexnet_tangents(n4.reshape(-1, 3)).reshape(-1, 4, 3), **kw).force_closure
        i4 = np.flatnonzero(fc4)[: args.four]
        sets["four"] = (p4[i4], n4[i4])

    with tempfile.TemporaryDirectory(prefix="bench_dexnet_") as tmp:
        inp, outp = os.path.join(tmp, "in.npz"), os.path.join(tmp, "out.npz")
        np.savez(inp, **{f"{k}_{s}": a for k, (p, n) in sets.items() for s, a in (("p", p), ("n", n))})
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
        errlog = os.path.join(tmp, "dexnet.stderr")
        print(f"running Dex-Net on {sum(len(p) for p, _ in sets.values())} grasps (single-threaded BLAS) ...", flush=True)
        with open(errlog, "w") as err:
            proc = subprocess.run([str(venv / "bin" / "python"), __file__, "--dexnet-worker", inp, outp],
                                  stdout=subprocess.PIPE, stderr=err, text=True, env=env)
        stderr = Path(errlog).read_text()
        if proc.returncode != 0:
            print("DEX-NET FAILED while evaluating; no comparison made.\n" + stderr[-3000:])
            sys.exit(0)
        qhull_noise = sum(1 for line in stderr.splitlines() if line.startswith("QH"))
        dex = dict(np.load(outp))

        # Dex-Net's tangents for graspy, and the large timing batch with the reimplementation.
        gin, gout = os.path.join(tmp, "g_in.npz"), os.path.join(tmp, "g_out.npz")
        payload = {"reps": np.array(args.reps)}
        for k, (p, n) in sets.items():
            payload.update({k + "_p": p, k + "_n": n, k + "_t": dex[k + "_t1"]})
        if args.batch:
            pb, nb = p3[: args.batch], n3[: args.batch]
            payload.update({"three_bigp": pb, "three_bign": nb,
                            "three_bigt": dexnet_tangents(nb.reshape(-1, 3)).reshape(nb.shape)})
        np.savez(gin, **payload)
        genv = dict(os.environ, RAYON_NUM_THREADS="1")
        print("timing graspy (RAYON_NUM_THREADS=1) ...", flush=True)
        subprocess.run([sys.executable, __file__, "--graspy-child", gin, gout], env=genv, check=True)
        gt = dict(np.load(gout))

    print()
    print(f"qhull messages on Dex-Net's stderr: {qhull_noise} lines (QH6154 etc., for rank-deficient grasps)")
    rows = []
    all_rel = []
    for k, (p, n) in sets.items():
        t1 = dex[k + "_t1"]
        mine = evaluate(p, n, tangents=t1, **kw)
        # Conventions: Dex-Net's grasp matrix against graspy's primitive wrenches, same tangents.
        gdiff = 0.0
        for i in range(len(p)):
            W = primitive_wrenches(p[i], n[i], center=np.zeros(3), torque_radius=RADIUS, mu=MU, cone_edges=EDGES, tangents=t1[i])
            gdiff = max(gdiff, float(np.abs(W.T - dex[k + "_G"][i]).max()))
        # The reimplemented tangent frame (this numpy/LAPACK) against the one Dex-Net used.
        t_re = dexnet_tangents(n.reshape(-1, 3)).reshape(n.shape)
        tdiff = float(np.abs(t_re - t1).max())
        # With graspy's default tangent instead: how far the pyramid orientation moves epsilon.
        dflt = evaluate(p, n, **kw)
        eps_d, eps_g = dex[k + "_eps"], mine.epsilon
        fc_d, fc_g = eps_d > 0, mine.force_closure.astype(bool)
        both = fc_d & fc_g
        rel = np.abs(eps_g[both] - eps_d[both]) / eps_d[both]
        all_rel.extend(rel.tolist())
        rel_default = np.abs(dflt.epsilon[both] - eps_d[both]) / eps_d[both]
        print(f"\n[{k} contacts: {len(p)} grasps]")
        print(f"  max |Dex-Net G - graspy primitive_wrenches| = {gdiff:.2e}   (same tangents)")
        print(f"  max |reimplemented t1 - Dex-Net t1|          = {tdiff:.2e}")
        print(f"  force closure: Dex-Net eps>0 {int(fc_d.sum())}, graspy {int(fc_g.sum())}, both {int(both.sum())}, "
              f"disagree {int((fc_d != fc_g).sum())}")
        for i in np.flatnonzero(fc_d != fc_g):
            print(f"    grasp {i}: Dex-Net eps {eps_d[i]:.3e} (QP min norm {dex[k + '_min_norm'][i]:.2e}, "
                  f"{dex[k + '_nonzero'][i]} weights > 1e-4), graspy FC {fc_g[i]} eps {eps_g[i]:.3e}")
        if both.any():
            print(f"  epsilon, both FC: relative difference median {np.median(rel):.2e}, max {rel.max():.2e}; "
                  f"absolute max {np.abs(eps_g[both] - eps_d[both]).max():.2e}")
            print(f"  epsilon range {eps_d[both].min():.4g} .. {eps_d[both].max():.4g}; graspy - Dex-Net < 0 on "
                  f"{int((eps_g[both] < eps_d[both]).sum())} of {int(both.sum())}")
            for name in ("default_noreg", "tight_reg", "tight_noreg"):
                e = dex[k + "_" + name][both]
                ok = np.isfinite(e)
                if ok.any():
                    r = np.abs(eps_g[both][ok] - e[ok]) / e[ok]
                    label = {"default_noreg": "default cvxopt tolerances, no regulariser",
                             "tight_reg": "cvxopt tolerances 1e-13, regulariser 1e-10",
                             "tight_noreg": "cvxopt tolerances 1e-13, no regulariser"}[name]
                    print(f"  Dex-Net's facet QPs re-run, {label}: relative difference to graspy "
                          f"median {np.median(r):.2e}, max {r.max():.2e} ({int(ok.sum())} grasps)")
            print(f"  (graspy's own default tangent instead: relative difference median {np.median(rel_default):.2e}, "
                  f"max {rel_default.max():.2e})")
        secs = dex[k + "_secs"]
        per = gt[k + "_per_grasp"]
        ratio = secs / per
        sel = {"all": np.ones(len(p), bool), "FC": fc_d, "not FC": ~fc_d}
        if k == "three":
            first = np.zeros(len(p), bool)
            first[: args.three] = True
            sel = {f"first {args.three} (unselected)": first, **sel}
        print(f"  graspy per grasp on this set: median {np.median(per) * 1e6:.1f} us, mean {per.mean() * 1e6:.1f} us, "
              f"max {per.max() * 1e6:.1f} us; the whole set as one batch: "
              f"{float(gt[k + '_batch_once']) / len(p) * 1e6:.1f} us per grasp")
        for name, m in sel.items():
            if m.any():
                rows.append((k, name, int(m.sum()), np.median(secs[m]) * 1e3, np.median(dex[k + "_fcl1_secs"][m]) * 1e3,
                             np.median(dex[k + "_facets"][m]), np.median(per[m]) * 1e6, np.median(ratio[m])))
        if k + "_big_seconds" in gt:
            big = float(gt[k + "_big_seconds"]) / args.batch
            print(f"  graspy large batch: {args.batch} grasps on 1 thread, {big * 1e6:.1f} us per grasp "
                  f"(FC share {float(gt[k + '_big_fc']):.2f})")

    print()
    print(f"{'set':>6} {'grasps':>28} {'n':>3} {'Dex-Net ms':>11} {'of which fc_L1':>15} {'facets':>7} "
          f"{'graspy us':>10} {'ratio':>9}")
    for k, name, cnt, dms, fms, fac, gus, r in rows:
        print(f"{k:>6} {name:>28} {cnt:>3} {dms:>11.1f} {fms:>15.1f} {fac:>7.0f} {gus:>10.1f} {r:>8.0f}x")
    print("(medians per grasp; Dex-Net = the whole grasp_quality call, 'of which fc_L1' = "
          "ferrari_canny_L1 alone on the prebuilt forces and torques; graspy = 1 thread, each grasp "
          f"repeated {args.reps} times in one batch, best of 3; ratio = median of per-grasp ratios)")
    if all_rel:
        a = np.array(all_rel)
        print(f"\nagreement on {len(a)} grasps in FC for both: relative epsilon difference median {np.median(a):.2e}, "
              f"95th percentile {np.percentile(a, 95):.2e}, max {a.max():.2e}")
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
