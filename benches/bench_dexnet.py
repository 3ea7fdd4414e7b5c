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
    "numpy<2",
    "scipy",
    "cvxopt",
    "pyhull",
    "matplotlib",
    "ipython",
    "trimesh",
    "scikit-learn",
    "scikit-image",
    "autolab_core",
]


def grasps(n: int, contacts: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Copied from benches/bench_quality.py: contacts on a 5 cm sphere, inward normals + noise."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, contacts, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=2, keepdims=True)
    nrm = -p / np.linalg.norm(p, axis=2, keepdims=True) + 0.35 * rng.normal(size=(n, contacts, 3))
    nrm /= np.linalg.norm(nrm, axis=2, keepdims=True)
    return p, nrm


def dexnet_tangents(n_in: np.ndarray, max_samples: int = 1000, chunk: int = 4096) -> np.ndarray:
    """Dex-Net's `Contact3D.tangents()` t1 for inward normals n_in (M, 3), reimplemented.

    SVD of the 3x1 normal: U[:,1], U[:,2] span the tangent plane (y flipped for a right-handed
    frame); t1 is then rotated in that plane to maximise its x component over a 1000-step grid
    (theta accumulated by repeated addition, strict '>' from 0, so the first maximum wins and
    theta = 0 when no candidate has a positive x component). The same floating-point operations
    as Dex-Net's loop, vectorised. Only used for the large timing batch and to pick the
    subsample: the comparison uses the tangents Dex-Net itself computed (another LAPACK build may
    return a different, equally valid, null-space basis from the SVD); the two are compared.
    """
    thetas = np.empty(max_samples)
    theta, d_theta = 0.0, 2 * np.pi / float(max_samples)
    for i in range(max_samples):
        thetas[i] = theta
        theta = theta + d_theta
    cos_t, sin_t = np.cos(thetas), np.sin(thetas)
    out = np.empty_like(n_in)
    for s in range(0, len(n_in), chunk):
        d = n_in[s : s + chunk]
        u = np.linalg.svd(d[:, :, None])[0]  # (m, 3, 3), one 3x1 SVD per normal
        x, y = u[:, :, 1], u[:, :, 2]
        flip = np.einsum("ij,ij->i", np.cross(x, y), d) < 0
        y = np.where(flip[:, None], -y, y)
        scores = cos_t[None, :] * x[:, 0:1] + sin_t[None, :] * y[:, 0:1]
        best = np.argmax(scores, axis=1)
        max_theta = np.where(scores[np.arange(len(d)), best] > 0, thetas[best], 0.0)
        out[s : s + chunk] = np.cos(max_theta)[:, None] * x + np.sin(max_theta)[:, None] * y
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


def fcl1_facets(G: np.ndarray, reg: float) -> tuple[float, int]:
    """ferrari_canny_L1's last step (min over pyhull's facets of the facet's min-norm point) with
    regulariser `reg`, the same QP as Dex-Net's min_norm_vector_in_facet but checking cvxopt's
    status (Dex-Net does not). Returns (value, number of facet QPs not solved to 'optimal'):
    without the regulariser, a facet through the origin has a singular P and cvxopt may stop
    early and return a meaningless objective."""
    import cvxopt as cvx
    import pyhull.convex_hull as cvh

    best, bad = sys.float_info.max, 0
    for v in cvh.ConvexHull(G.T).vertices:
        if np.max(np.array(v)) < G.shape[1]:
            f = G[:, v]
            dim = f.shape[1]
            P = cvx.matrix(2 * (f.T.dot(f) + reg * np.eye(dim)))
            sol = cvx.solvers.qp(
                P,
                cvx.matrix(np.zeros((dim, 1))),
                cvx.matrix(-np.eye(dim)),
                cvx.matrix(np.zeros((dim, 1))),
                cvx.matrix(np.ones((1, dim))),
                cvx.matrix(np.ones(1)),
            )
            bad += sol["status"] != "optimal"
            # max(., 0): a facet through the origin can give an objective of -1e-17, whose sqrt
            # is NaN and would be skipped by the '<' comparison (as it would be in Dex-Net).
            best = min(best, float(np.sqrt(max(sol["primal objective"], 0.0))))
    return best, bad


def dexnet_worker(inp: str, outp: str, diagnose: bool = True) -> None:
    import logging

    logging.disable(logging.CRITICAL)  # "Zero not in interior of convex hull" etc.
    quality, contacts, grasp_mod, graspable_object, gqc = _import_dexnet()
    import cvxopt as cvx
    import pyhull.convex_hull as cvh

    PGM = quality.PointGraspMetrics3D
    data = np.load(inp)
    params = gqc.QuasiStaticGraspQualityConfig(
        {
            "quality_method": "ferrari_canny_L1",
            "friction_coef": MU,
            "num_cone_faces": EDGES,
            "soft_fingers": False,
            "quality_type": "quasi_static",
            "check_approach": False,
            "all_contacts_required": True,
            "torque_scaling": 1.0 / RADIUS,
            "wrench_norm_thresh": 1e-3,
            "wrench_regularizer": 1e-10,
        }
    )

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
                        value, bad = fcl1_facets(G, reg)
                        col[i] = value if bad == 0 else np.nan
                        if bad:
                            print(f"  {key} {i}: {bad} facet QPs not optimal (reg {reg})", file=sys.stderr)
                    except Exception as e:  # cvxopt may stop on a singular KKT system
                        print(f"  {key} {i}: facet QP failed: {e}", file=sys.stderr)
                        col[i] = np.nan
                cvx.solvers.options.clear()
                cvx.solvers.options.update(saved)
            print(f"  dexnet {key} {i + 1}/{n}: eps {q:.6g}, {secs[i] * 1e3:.1f} ms, {facets[i]} facets", file=sys.stderr, flush=True)
        out.update(
            {
                key + "_eps": eps,
                key + "_secs": secs,
                key + "_fcl1_secs": fcl1_secs,
                key + "_t1": t1,
                key + "_G": gmat,
                key + "_facets": facets,
                key + "_min_norm": min_norm,
                key + "_nonzero": nonzero,
                key + "_tight_reg": tight_reg,
                key + "_tight_noreg": tight_noreg,
                key + "_default_noreg": default_noreg,
            }
        )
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
                why = [
                    line.strip()[:160]
                    for line in (proc.stdout + proc.stderr).splitlines()
                    if "ERROR" in line and "from versions" not in line
                ][-3:]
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
    """Times graspy on the very grasps Dex-Net ran. Each selection is tiled `reps` times in
    its own order (0..m-1, 0..m-1, ...) and timed as one batch: per-grasp mean, best of 3.
    Repeating each grasp consecutively instead runs about twice as fast (caches and branch
    predictors see the same grasp again), so that figure is reported only as a side note."""
    from graspy.quality import evaluate

    data = np.load(inp)
    reps = int(data["reps"])
    out = {}
    kw = dict(center=np.zeros(3), torque_radius=RADIUS, mu=MU, cone_edges=EDGES, volume=False)

    def best_of(p, n, t, runs=3):
        best = np.inf
        for _ in range(runs):
            s = time.perf_counter()
            evaluate(p, n, tangents=t, **kw)
            best = min(best, time.perf_counter() - s)
        return best / len(p)

    for key in [k[:-2] for k in data.files if k.endswith("_p")]:
        p, n, t = data[key + "_p"], data[key + "_n"], data[key + "_t"]
        evaluate(p[:10], n[:10], tangents=t[:10], **kw)  # warm-up
        for name in [f[len(key) + 6 :] for f in data.files if f.startswith(key + "__sel_")]:
            idx = data[key + "__sel_" + name]
            if len(idx):
                tiled = [np.tile(a[idx], (reps, 1, 1)) for a in (p, n, t)]
                out[key + "__tiled_" + name] = np.array(best_of(*tiled))
        per = np.zeros(len(p))
        for i in range(len(p)):
            per[i] = best_of(*(np.repeat(a[i : i + 1], reps, axis=0) for a in (p, n, t)))
        out[key + "_repeated"] = per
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
    ap.add_argument("--venv", type=Path, default=Path("/tmp/dexnet-venv"), help="throwaway venv for Dex-Net (outside the repo)")
    ap.add_argument("--three", type=int, default=30, help="the first N of bench_quality's 300 reference 3-contact grasps")
    ap.add_argument("--fc", type=int, default=30, help="up to N further ones of those 300, taken only if in force closure")
    ap.add_argument("--four", type=int, default=6, help="the first N of bench_quality's 300 4-contact grasps that are in force closure")
    ap.add_argument("--two", type=int, default=20, help="random 2-contact grasps (same generator, seed 1002)")
    ap.add_argument("--reps", type=int, default=300, help="graspy: each timed set is tiled this often")
    ap.add_argument("--batch", type=int, default=100_000, help="graspy: bench_quality's large 3-contact batch, 1 thread (0: skip)")
    ap.add_argument("--no-diagnose", action="store_true", help="skip re-running Dex-Net's facet QPs with tight tolerances")
    ap.add_argument("--dexnet-worker", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--graspy-child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.dexnet_worker:
        dexnet_worker(*args.dexnet_worker, diagnose=os.environ.get("BENCH_DEXNET_DIAGNOSE", "1") == "1")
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

    import graspy
    from graspy.quality import evaluate, primitive_wrenches

    core = Path(graspy._core.__file__)
    built = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(core.stat().st_mtime))
    print(
        f"machine: {os.cpu_count()} CPUs; graspy {getattr(graspy, '__version__', '?')} ({core.name} built {built}), numpy {np.__version__}"
    )
    kw = dict(center=np.zeros(3), torque_radius=RADIUS, mu=MU, cone_edges=EDGES, volume=False)

    def with_dexnet_frame(p, n):
        return evaluate(p, n, tangents=dexnet_tangents(n.reshape(-1, 3)).reshape(n.shape), **kw)

    # The subsample: bench_quality's scipy-reference grasps (grasps(300, C, 1000 + C)), so the
    # same grasps as there. 3 contacts: the first --three (unselected: 85 % are not in force
    # closure), then later ones that graspy, with Dex-Net's frame, finds in force closure, for
    # enough non-zero epsilons to compare. 4 contacts: force-closure ones only.
    sets = {}
    p3, n3 = grasps(300, 3, 1003)
    fc3 = with_dexnet_frame(p3, n3).force_closure
    idx3 = list(range(args.three)) + [i for i in range(args.three, 300) if fc3[i]][: args.fc]
    sets["three"] = (p3[idx3], n3[idx3])
    if args.four:
        p4, n4 = grasps(300, 4, 1004)
        i4 = np.flatnonzero(with_dexnet_frame(p4, n4).force_closure)[: args.four]
        sets["four"] = (p4[i4], n4[i4])
    if args.two:
        sets["two"] = grasps(args.two, 2, 1002)

    with tempfile.TemporaryDirectory(prefix="bench_dexnet_") as tmp:
        inp, outp = os.path.join(tmp, "in.npz"), os.path.join(tmp, "out.npz")
        np.savez(inp, **{f"{k}_{s}": a for k, (p, n) in sets.items() for s, a in (("p", p), ("n", n))})
        env = dict(
            os.environ,
            OPENBLAS_NUM_THREADS="1",
            OMP_NUM_THREADS="1",
            MKL_NUM_THREADS="1",
            BENCH_DEXNET_DIAGNOSE="0" if args.no_diagnose else "1",
        )
        errlog = os.path.join(tmp, "dexnet.stderr")
        total = sum(len(p) for p, _ in sets.values())
        print(f"running Dex-Net on {total} grasps (single-threaded BLAS; progress on stderr in {errlog}) ...", flush=True)
        with open(errlog, "w") as err:
            proc = subprocess.run(
                [str(venv / "bin" / "python"), __file__, "--dexnet-worker", inp, outp],
                stdout=subprocess.PIPE,
                stderr=err,
                text=True,
                env=env,
            )
        stderr = Path(errlog).read_text()
        if proc.returncode != 0:
            print("DEX-NET FAILED while evaluating; no comparison made.\n" + stderr[-3000:])
            sys.exit(0)
        qhull_noise = sum(1 for line in stderr.splitlines() if line.startswith("QH"))
        dex = dict(np.load(outp))

        # Selections for timing, from Dex-Net's verdict (epsilon > 0).
        sel = {}
        for k, (p, _) in sets.items():
            fc_d = dex[k + "_eps"] > 0
            sel[k] = {"all": np.arange(len(p)), "FC": np.flatnonzero(fc_d), "not FC": np.flatnonzero(~fc_d)}
            if k == "three":
                sel[k] = {f"first {args.three} (unselected)": np.arange(min(args.three, len(p))), **sel[k]}

        # graspy gets Dex-Net's own tangents; the large batch gets the reimplemented ones.
        gin, gout = os.path.join(tmp, "g_in.npz"), os.path.join(tmp, "g_out.npz")
        payload = {"reps": np.array(args.reps)}
        for k, (p, n) in sets.items():
            payload.update({k + "_p": p, k + "_n": n, k + "_t": dex[k + "_t1"]})
            payload.update({f"{k}__sel_{name}": idx for name, idx in sel[k].items()})
        if args.batch:
            pb, nb = grasps(args.batch, 3, 1003)
            payload.update({"three_bigp": pb, "three_bign": nb, "three_bigt": dexnet_tangents(nb.reshape(-1, 3)).reshape(nb.shape)})
        np.savez(gin, **payload)
        print("timing graspy (RAYON_NUM_THREADS=1, fresh process) ...", flush=True)
        subprocess.run([sys.executable, __file__, "--graspy-child", gin, gout], env=dict(os.environ, RAYON_NUM_THREADS="1"), check=True)
        gt = dict(np.load(gout))

    print(f"qhull messages on Dex-Net's stderr: {qhull_noise} lines (QH6154 'initial simplex is flat' for rank-5 grasps)")
    rows, all_rel, all_abs = [], [], []
    for k, (p, n) in sets.items():
        t1 = dex[k + "_t1"]
        mine = evaluate(p, n, tangents=t1, **kw)
        # Conventions: Dex-Net's grasp matrix against graspy's primitive wrenches, same tangents.
        gdiff = 0.0
        for i in range(len(p)):
            W = primitive_wrenches(p[i], n[i], center=np.zeros(3), torque_radius=RADIUS, mu=MU, cone_edges=EDGES, tangents=t1[i])
            gdiff = max(gdiff, float(np.abs(W.T - dex[k + "_G"][i]).max()))
        tdiff = float(np.abs(dexnet_tangents(n.reshape(-1, 3)).reshape(n.shape) - t1).max())
        dflt = evaluate(p, n, **kw)  # graspy's own default tangent
        eps_d, eps_g = dex[k + "_eps"], mine.epsilon
        fc_d, fc_g = eps_d > 0, mine.force_closure.astype(bool)
        both = fc_d & fc_g
        print(f"\n[{k} contacts: {len(p)} grasps]")
        print(f"  max |Dex-Net grasp matrix - graspy primitive_wrenches| = {gdiff:.1e} (Dex-Net's tangents given to graspy)")
        print(f"  max |reimplemented Dex-Net t1 - the t1 Dex-Net used|    = {tdiff:.1e}")
        print(
            f"  in force closure: Dex-Net (eps > 0) {int(fc_d.sum())}, graspy {int(fc_g.sum())}, both {int(both.sum())}, "
            f"verdicts differ {int((fc_d != fc_g).sum())}"
        )
        for i in np.flatnonzero(fc_d != fc_g):
            # The arbiter: scipy's qhull on the same wrenches (Dex-Net's G).
            from scipy.spatial import ConvexHull

            off = ConvexHull(dex[k + "_G"][i].T).equations[:, -1]
            print(
                f"    grasp {i}: Dex-Net eps {eps_d[i]:.3e} (all-columns QP min norm {dex[k + '_min_norm'][i]:.1e}, "
                f"{dex[k + '_nonzero'][i]} weights > 1e-4; facet QPs with tolerances 1e-13: {dex[k + '_tight_reg'][i]:.1e} "
                f"with the regulariser, {dex[k + '_tight_noreg'][i]:.1e} without); graspy FC {bool(fc_g[i])}, "
                f"eps {eps_g[i]:.3e}; scipy qhull: max facet offset {off.max():.1e}, "
                f"{int((np.abs(off) < 1e-9).sum())} of {len(off)} facets within 1e-9 of the origin"
            )
        if both.any():
            rel = np.abs(eps_g[both] - eps_d[both]) / eps_d[both]
            all_rel.extend(rel.tolist())
            all_abs.extend(np.abs(eps_g[both] - eps_d[both]).tolist())
            print(
                f"  epsilon where both are in FC: relative difference median {np.median(rel):.1e}, max {rel.max():.1e}; "
                f"absolute max {np.abs(eps_g[both] - eps_d[both]).max():.1e}; Dex-Net larger on "
                f"{int((eps_d[both] > eps_g[both]).sum())} of {int(both.sum())}; eps {eps_d[both].min():.3g} .. {eps_d[both].max():.3g}"
            )
            for name, label in (
                ("default_noreg", "default tolerances, no regulariser"),
                ("tight_reg", "tolerances 1e-13, regulariser 1e-10"),
                ("tight_noreg", "tolerances 1e-13, no regulariser"),
            ):
                e = dex[k + "_" + name][both]
                ok = np.isfinite(e)
                if ok.any():
                    r = np.abs(eps_g[both][ok] - e[ok]) / e[ok]
                    print(f"    Dex-Net's facet QPs re-run, {label:38s}: vs graspy median {np.median(r):.1e}, max {r.max():.1e}")
            rd = np.abs(dflt.epsilon[both] - eps_d[both]) / eps_d[both]
            print(
                f"  graspy with its own default tangent instead: vs Dex-Net median {np.median(rd):.1e}, max {rd.max():.1e}; "
                f"FC verdicts differ on {int((dflt.force_closure.astype(bool) != fc_d).sum())}"
            )
        secs, fsecs, rep = dex[k + "_secs"], dex[k + "_fcl1_secs"], gt[k + "_repeated"]
        for name, idx in sel[k].items():
            if len(idx):
                g = float(gt[f"{k}__tiled_{name}"])
                rows.append(
                    (
                        k,
                        name,
                        len(idx),
                        np.median(secs[idx]) * 1e3,
                        np.mean(secs[idx]) * 1e3,
                        np.median(fsecs[idx]) * 1e3,
                        np.median(dex[k + "_facets"][idx]),
                        g * 1e6,
                        np.median(rep[idx]) * 1e6,
                        np.mean(secs[idx]) / g,
                    )
                )
        if k + "_big_seconds" in gt:
            big = float(gt[k + "_big_seconds"]) / args.batch
            print(
                f"  graspy, bench_quality's batch grasps({args.batch}, 3, 1003) with Dex-Net's frame, 1 thread: "
                f"{big * 1e6:.1f} us per grasp (FC share {float(gt[k + '_big_fc']):.2f})"
            )

    print()
    print(
        f"{'set':>5} {'grasps':>22} {'n':>3} | {'Dex-Net ms':>10} {'mean':>7} {'fc_L1 ms':>8} {'facets':>6} | "
        f"{'graspy us':>9} {'(repeat)':>8} | {'ratio':>7}"
    )
    for k, name, cnt, dmed, dmean, fmed, fac, gus, grep, r in rows:
        print(f"{k:>5} {name:>22} {cnt:>3} | {dmed:>10.1f} {dmean:>7.1f} {fmed:>8.1f} {fac:>6.0f} | {gus:>9.1f} {grep:>8.1f} | {r:>6.0f}x")
    print(
        "Dex-Net ms: median of the whole grasp_quality call (contacts, cones, torques, grasp matrix, hull, QPs);\n"
        "  mean: its mean; fc_L1 ms: median of ferrari_canny_L1 alone on prebuilt forces and torques;\n"
        "  facets: median pyhull facet count (one cvxopt QP each for FC grasps).\n"
        f"graspy us: mean per grasp, 1 thread, the same grasps tiled {args.reps} times as one batch (best of 3);\n"
        "  (repeat): median per grasp when each grasp is repeated consecutively - flattering, caches stay warm.\n"
        "ratio: Dex-Net mean / graspy mean on the same grasps."
    )
    if all_rel:
        a, b = np.array(all_rel), np.array(all_abs)
        print(
            f"\nepsilon agreement on the {len(a)} grasps both call force closure: relative difference median {np.median(a):.1e}, "
            f"95th percentile {np.percentile(a, 95):.1e}, max {a.max():.1e}; absolute max {b.max():.1e}"
        )
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
