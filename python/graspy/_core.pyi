# Type stubs for the compiled extension graspy._core (rust/graspy-py). Checked against the
# compiled module by tests/test_stubs.py (mypy.stubtest).
from collections.abc import Callable, Mapping, Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt

__version__: str

class GraspyError(Exception): ...
class MeshError(GraspyError): ...
class MeshFileNotFoundError(MeshError, FileNotFoundError): ...
class MeshPermissionError(MeshError, PermissionError): ...
class HandError(GraspyError): ...
class InputError(GraspyError): ...

@final
class Mesh:
    @staticmethod
    def load(path: str, units: str | None = None, weld_tolerance: float | None = None) -> Mesh: ...
    @staticmethod
    def from_arrays(
        vertices: npt.NDArray[np.float64],
        faces: npt.NDArray[np.int64],
        name: str = "<arrays>",
        units: str | None = None,
        weld_tolerance: float | None = None,
    ) -> Mesh: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def faces(self) -> npt.NDArray[np.uint32]: ...
    @property
    def face_labels(self) -> npt.NDArray[np.uint32]: ...
    @property
    def source(self) -> str: ...
    def report(self) -> dict[str, Any]: ...
    def warnings(self) -> list[dict[str, str]]: ...
    def closest_points(self, points: npt.NDArray[np.float64]) -> dict[str, npt.NDArray[np.float64]]: ...
    def contact_distances(self, points: npt.NDArray[np.float64], contacts_per_grasp: int) -> npt.NDArray[np.float64]: ...
    def contact_tolerance(self) -> float: ...

@final
class Hand:
    @staticmethod
    def preset(name: str) -> Hand: ...
    @staticmethod
    def from_text(source: str, text: str, format: str = "toml") -> Hand: ...
    @staticmethod
    def from_dict(data: Mapping[str, Any], source: str = "hand") -> Hand: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    def fingers(self, width: float) -> npt.NDArray[np.float64]: ...
    def boxes(self, opening: float, spread: float = 0.0) -> npt.NDArray[np.float64]: ...
    def __reduce__(self) -> tuple[Callable[[Mapping[str, Any], str], Hand], tuple[dict[str, Any], str]]: ...

def core_defaults() -> dict[str, float | str]: ...
def validate_grasps(text: str, shape: str = "document", first_index: int = 0) -> str | None: ...
def hand_presets() -> list[str]: ...
def mass_properties(mesh: Mesh, density: float) -> dict[str, Any]: ...

@final
class AnalysisOptions:
    def __new__(
        cls,
        *,
        density: float = ...,
        hand_size: float | None = None,
        hand_spread: float | None = None,
        sos_ks: float = ...,
        support_normal: Sequence[float] = ...,
        top_reachable: bool = True,
        deformable: bool = False,
        deformation_allowed: bool = False,
        non_convexity_threshold: float = ...,
    ) -> AnalysisOptions: ...
    def to_dict(self) -> dict[str, Any]: ...

def analyze_record(mesh: Mesh, hand: Hand, options: AnalysisOptions | None = None) -> dict[str, Any]: ...
def cip_responses(extents: npt.NDArray[np.float64], hand_size: float = 0.15, sos_ks: float = 1.0) -> npt.NDArray[np.float64]: ...
def quality_batch(
    points: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mu: npt.NDArray[np.float64],
    contacts_per_grasp: int,
    center: list[float],
    torque_radius: float,
    edges: int = 8,
    torsion: float = 0.0,
    tangents: npt.NDArray[np.float64] | None = None,
    linf: bool = False,
    volume: bool = True,
    ows: npt.NDArray[np.float64] | None = None,
    contact_torsion: npt.NDArray[np.float64] | None = None,
) -> dict[str, npt.NDArray[Any]]: ...
def primitive_wrenches(
    points: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mu: npt.NDArray[np.float64],
    center: list[float],
    torque_radius: float,
    edges: int = 8,
    torsion: float = 0.0,
    tangents: npt.NDArray[np.float64] | None = None,
) -> npt.NDArray[np.float64]: ...
def torque_radius(mesh: Mesh, center: list[float]) -> float: ...
def score_poses(
    mesh: Mesh,
    hand: Hand,
    poses: npt.NDArray[np.float64],
    openings: npt.NDArray[np.float64],
    spreads: npt.NDArray[np.float64],
    *,
    center: list[float],
    principal_axes: npt.NDArray[np.float64],
    torque_radius: float,
    mu: float,
    cone_edges: int,
    torsion: float,
    mass: float,
    weights: dict[str, float] | None = None,
    presses: npt.NDArray[np.bool_] | None = None,
) -> dict[str, npt.NDArray[Any]]: ...
def default_weights() -> dict[str, float]: ...
def robust_defaults() -> dict[str, float]: ...
def robust_quality(
    mesh: Mesh,
    hand: Hand,
    poses: npt.NDArray[np.float64],
    openings: npt.NDArray[np.float64],
    spreads: npt.NDArray[np.float64],
    *,
    center: list[float],
    torque_radius: float,
    mu: float,
    cone_edges: int,
    torsion: float,
    samples: int = 32,
    translation: float = 0.003,
    rotation: float = 0.05235987755982988,
    friction: float = 0.1,
    center_of_mass: float = 0.002,
    seed: int = 0,
    presses: npt.NDArray[np.bool_] | None = None,
) -> dict[str, npt.NDArray[np.float64]]: ...
def visual_criteria(
    contacts: npt.NDArray[np.float64], contacts_per_grasp: int, com: list[float], axes: npt.NDArray[np.float64]
) -> dict[str, npt.NDArray[np.float64]]: ...
def object_wrench_space(
    mesh: Mesh,
    center: list[float],
    torque_radius: float,
    mu: float = 0.5,
    edges: int = 8,
    samples: int = 300,
    seed: int = 0,
) -> npt.NDArray[np.float64]: ...
def sample_perturbations(
    n: int, *, position_sigma: float, rotation_sigma: float, kind: str, center: list[float], diagonal: float, seed: int
) -> dict[str, npt.NDArray[np.float64]]: ...
def perturbations_from_pairs(
    truth: npt.NDArray[np.float64], estimate: npt.NDArray[np.float64], kind: str, diagonal: float
) -> dict[str, npt.NDArray[np.float64]]: ...
def compose_poses(deltas: npt.NDArray[np.float64], pose: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def convention_torque_radius(mesh: Mesh, center: list[float], convention: str) -> float: ...
def simox_ows_min_offset(
    mesh: Mesh, center: list[float], largest_extent: float, edges: int = 8, samples: int = 300, seed: int = 0
) -> float: ...
def convention_batch(
    points: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mu: npt.NDArray[np.float64],
    contacts_per_grasp: int,
    center: list[float],
    torque_radius: float,
    convention: str,
    edges: int = 8,
    tangents: npt.NDArray[np.float64] | None = None,
    simox_ows_min_offset: float = ...,
) -> dict[str, npt.NDArray[Any]]: ...
def dexnet_tangents(normals: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...

@final
class PlanOptions:
    def __new__(
        cls,
        *,
        samples: int = 2000,
        rotations: int = 4,
        mu: float = ...,
        cone_edges: int = ...,
        torsion: float | None = None,
        seed: int = 0,
        top: int = 20,
        torque_radius: float | None = None,
        weights: Mapping[str, float] = ...,
        diverse: float = ...,
        min_hold: float = ...,
    ) -> PlanOptions: ...
    def to_dict(self) -> dict[str, Any]: ...

def plan_record(
    mesh: Mesh,
    hand: Hand,
    options: PlanOptions | None = None,
    analysis: AnalysisOptions | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> dict[str, Any]: ...
def cops_section(mesh: Mesh, normal: tuple[float, float, float] | list[float]) -> dict[str, Any]: ...
def cops_prepare(points: npt.NDArray[np.float64], count: int, normals: npt.NDArray[np.float64] | None = None) -> dict[str, Any]: ...

@final
class CopsRules:
    def __new__(cls, **rules: Mapping[str, Any] | None) -> CopsRules: ...
    def to_dict(self) -> dict[str, Any]: ...

def cops_map(
    points: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    *,
    nga: float,
    mass: float,
    barycenter: tuple[float, float] | list[float],
    start: tuple[float, float] | list[float],
    rules: CopsRules,
) -> npt.NDArray[np.float64]: ...
def cops_kernel_width() -> str: ...
def cops_terms(
    points: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    pairs: npt.NDArray[np.int64],
    *,
    nga: float,
    mass: float,
    barycenter: tuple[float, float] | list[float],
    start: tuple[float, float] | list[float],
    rules: CopsRules,
) -> dict[str, npt.NDArray[np.float64]]: ...
def cops_local_minima(map: npt.NDArray[np.float64], count: int, separation: int) -> npt.NDArray[np.int64]: ...
def cops_quality_index(map: npt.NDArray[np.float64], pairs: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]: ...
def planar_outline(points: npt.NDArray[np.float64]) -> dict[str, Any]: ...
def planar_candidates(points: npt.NDArray[np.float64], hand: Hand, sampling: list[int]) -> npt.NDArray[np.float64]: ...
def planar_evaluate(points: npt.NDArray[np.float64], hand: Hand, poses: npt.NDArray[np.float64]) -> dict[str, npt.NDArray[Any]]: ...
def error_table(name: str) -> npt.NDArray[np.float64]: ...
def knn_posteriors(
    train: npt.NDArray[np.float64],
    labels: npt.NDArray[np.uint8],
    queries: npt.NDArray[np.float64],
    scales: npt.NDArray[np.float64],
    *,
    k: int,
    t: float,
    train_groups: npt.NDArray[np.int64] | None = None,
    query_groups: npt.NDArray[np.int64] | None = None,
) -> npt.NDArray[np.float64]: ...
def knn_decide(posteriors: npt.NDArray[np.float64], table: str) -> dict[str, npt.NDArray[Any]]: ...
def knn_choose(
    features: npt.NDArray[np.float64],
    labels: npt.NDArray[np.uint8],
    scales: npt.NDArray[np.float64],
    *,
    ks: list[int],
    ts: list[float],
    table: str,
) -> dict[str, float]: ...
def knn_size_sensitivity(
    features: npt.NDArray[np.float64],
    labels: npt.NDArray[np.uint8],
    groups: npt.NDArray[np.int64],
    scales: npt.NDArray[np.float64],
    *,
    sizes: list[int],
    repeats: int,
    seed: int,
    k: int,
    t: float,
    tables: list[str],
) -> npt.NDArray[np.float64]: ...
def knn_summary(predicted: npt.NDArray[np.uint8], real: npt.NDArray[np.uint8], table: str) -> dict[str, Any]: ...
def bezier_fit(points: npt.NDArray[np.float64]) -> dict[str, npt.NDArray[np.float64]]: ...
def bezier_fit_fixed(points: npt.NDArray[np.float64], c0: list[float], c1: list[float]) -> npt.NDArray[np.float64]: ...
def bezier_eval(control: npt.NDArray[np.float64], ts: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def bezier_split(control: npt.NDArray[np.float64], t: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def bezier_length(control: npt.NDArray[np.float64]) -> float: ...
def bezier_duration(previous: float, old_remaining: npt.NDArray[np.float64], replanned: npt.NDArray[np.float64]) -> float: ...
def bezier_parameters_at(control: npt.NDArray[np.float64], fractions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def tactile_correction(extensions: list[float], inter_finger: float) -> tuple[float, float]: ...
def tactile_simulate(
    polygon: npt.NDArray[np.float64],
    *,
    object: list[float],
    start: list[float],
    inter_finger: float,
    alpha_threshold: float,
    z_threshold: float,
    max_corrections: int,
) -> dict[str, Any]: ...

@final
class ReachMap:
    def __new__(
        cls,
        cells: int,
        cell: float,
        low: list[float],
        bins: npt.NDArray[np.float64],
        bits: npt.NDArray[np.uint64],
        samples: int,
    ) -> ReachMap: ...
    @property
    def cells(self) -> int: ...
    @property
    def cell(self) -> float: ...
    @property
    def low(self) -> list[float]: ...
    @property
    def samples(self) -> int: ...
    def bins(self) -> npt.NDArray[np.float64]: ...
    def bits(self) -> npt.NDArray[np.uint64]: ...
    def reachability(self) -> npt.NDArray[np.float64]: ...
    def centres(self) -> npt.NDArray[np.float64]: ...
    def region_centres(self, k: int, seed: int) -> npt.NDArray[np.float64]: ...
    def reachable(
        self, points: npt.NDArray[np.float64], directions: npt.NDArray[np.float64], tolerance: float
    ) -> npt.NDArray[np.bool_]: ...
    def plan(
        self,
        start: list[float],
        goal: list[float],
        goal_direction: list[float],
        blocked: npt.NDArray[np.bool_],
        turn_weight: float,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None: ...
    def blocked(
        self,
        boxes: npt.NDArray[np.float64],
        clearance: float,
        mesh: Mesh | None = None,
        pose: npt.NDArray[np.float64] | None = None,
    ) -> npt.NDArray[np.bool_]: ...

@final
class Arm:
    @staticmethod
    def preset(name: str) -> Arm: ...
    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> Arm: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def reach(self) -> float: ...
    def __reduce__(self) -> tuple[Callable[[Mapping[str, Any]], Arm], tuple[dict[str, Any]]]: ...

def reach_build(
    arm: Arm,
    *,
    cells: int,
    half_size: float,
    bins: int,
    samples: int,
    seed: int,
    progress: Callable[[int], object] | None = None,
) -> ReachMap: ...
def arm_presets() -> list[str]: ...
def stereo_check_cameras(cameras_json: str) -> int: ...
def stereo_cns(grey: npt.NDArray[np.float32], sigma: float, fixed: bool = False) -> npt.NDArray[np.float32]: ...
def stereo_contours(
    mesh: Mesh,
    cameras_json: str,
    pose: npt.NDArray[np.float64],
    spacing: float,
    labels: list[int] | None = None,
    occlusion: bool = True,
    crease_deg: float = 40.0,
) -> list[tuple[npt.NDArray[np.int32], npt.NDArray[np.float32], int]]: ...
def stereo_render(
    mesh: Mesh,
    cameras_json: str,
    pose: npt.NDArray[np.float64],
    clutter: list[int],
    distance: float,
    noise: float,
    seed: int,
    with_object: bool = True,
) -> list[npt.NDArray[np.uint8]]: ...
def stereo_render_styled(
    mesh: Mesh,
    cameras_json: str,
    pose: npt.NDArray[np.float64],
    extras: list[tuple[Mesh, npt.NDArray[np.float64], float]],
    clutter: list[int],
    distance: float,
    seed: int,
    light: list[float],
    ambient: float,
    gain: float,
    object_texture: float,
    texture_cell: float,
    background_texture: float,
    background_cell: float,
    blur: float | None,
    noise: float,
) -> list[npt.NDArray[np.uint8]]: ...
def stereo_detect(
    mesh: Mesh,
    cameras_json: str,
    images: list[npt.NDArray[np.float32]],
    sigma: float,
    orientations: npt.NDArray[np.float64],
    depth: list[float] | None,
    top: int,
    spacing: float,
    clipped_weight: float,
    steps: list[float],
    iterations: int,
    symmetry: str,
    init_pose: npt.NDArray[np.float64] | None = None,
    labels: list[int] | None = None,
    search_level: int | None = None,
    occlusion: bool = True,
    crease_deg: float = 40.0,
    support_plane: list[float] | None = None,
) -> tuple[list[tuple[npt.NDArray[np.float64], float, float, list[float]]], float]: ...
def stereo_response(
    mesh: Mesh,
    cameras_json: str,
    images: list[npt.NDArray[np.float32]],
    sigma: float,
    pose: npt.NDArray[np.float64],
    spacing: float,
    clipped_weight: float,
    labels: list[int] | None = None,
) -> float: ...
def stereo_profile(
    mesh: Mesh,
    cameras_json: str,
    images: list[npt.NDArray[np.float32]],
    sigma: float,
    pose: npt.NDArray[np.float64],
    spacing: float,
    repeats: int,
) -> tuple[float, float, float, int, int, float, int]: ...
def interrupt() -> None: ...
