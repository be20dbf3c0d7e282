"""Collision model of the UR5e, the 2F-85, the held object, the table and the receiver's hand.

Links are capsules on the DH frames (with the UR5e's 0.138 m shoulder offset), the
gripper the boxes of `pipeline.gripper` (fingers, linkage, body) in the grasp frame, the held object its
trimesh mesh as an fcl BVH, the table a box, the receiver a hand box plus a forearm
capsule. python-fcl answers both "in collision?" and "how far?" (the hand
clearance the safety envelope and the metrics report).
"""
from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass

import fcl
import numpy as np

from pipeline.delivery.frames import make_T, min_rotation
from pipeline.gripper import ROBOTIQ_2F85, GripperModel
from pipeline.robot.kinematics import UR5E_A, UR5E_ALPHA, UR5E_D, link_frames

SHOULDER_OFFSET_M = 0.138

# (name, from frame index, to frame index, radius m, offset along the joint-2 axis)
LINK_CAPSULES: tuple[tuple[str, int, int, float, float], ...] = (
    ("base", 0, 1, 0.075, 0.0),
    ("upper_arm", 1, 2, 0.060, SHOULDER_OFFSET_M),
    ("forearm", 2, 3, 0.048, 0.0),
    ("wrist1", 3, 4, 0.045, 0.0),
    ("wrist2", 4, 5, 0.045, 0.0),
    ("wrist3", 5, 6, 0.042, 0.0),
)


@dataclass(frozen=True)
class HandVolume:
    """The receiver's hand (box in the hand frame) and forearm (capsule behind the wrist), world frame.

    Hand frame: X wrist -> middle finger, Z palm normal (design.md).
    """

    T_world_hand: np.ndarray
    box_min: tuple[float, float, float] = (-0.05, -0.045, -0.035)
    box_max: tuple[float, float, float] = (0.13, 0.045, 0.012)
    forearm_length_m: float = 0.25
    forearm_radius_m: float = 0.04

    @classmethod
    def from_hand(cls, T_world_hand: np.ndarray, **kw) -> "HandVolume":
        return cls(T_world_hand=np.asarray(T_world_hand, float), **kw)


def _capsule_transform(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    d = b - a
    L = float(np.linalg.norm(d))
    R = np.eye(3) if L < 1e-9 else min_rotation((0, 0, 1.0), d / L)
    return R, (a + b) / 2.0, L


def _tf(T: np.ndarray) -> fcl.Transform:
    return fcl.Transform(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def mesh_to_fcl(vertices: np.ndarray, faces: np.ndarray) -> fcl.BVHModel:
    m = fcl.BVHModel()
    m.beginModel(len(vertices), len(faces))
    m.addSubModel(np.asarray(vertices, float), np.asarray(faces, np.int32))
    m.endModel()
    return m


@dataclass(frozen=True)
class _MeshVolume:
    """An object mesh as fcl geometry plus its bounding sphere (object frame)."""

    geometry: fcl.BVHModel
    center: np.ndarray
    radius_m: float


_MESHES: OrderedDict[bytes, _MeshVolume] = OrderedDict()
_MESH_CACHE_SIZE = 32


def mesh_volume(vertices: np.ndarray, faces: np.ndarray) -> _MeshVolume:
    """The fcl BVH of a mesh, built once per mesh content (keyed by a hash of its arrays)."""
    v = np.ascontiguousarray(vertices, float)
    f = np.ascontiguousarray(faces, np.int32)
    key = hashlib.sha1(v.tobytes() + f.tobytes()).digest()
    hit = _MESHES.get(key)
    if hit is None:
        c = (v.min(axis=0) + v.max(axis=0)) / 2.0
        hit = _MeshVolume(mesh_to_fcl(v, f), c, float(np.max(np.linalg.norm(v - c, axis=1))) if len(v) else 0.0)
        _MESHES[key] = hit
        if len(_MESHES) > _MESH_CACHE_SIZE:
            _MESHES.popitem(last=False)
    else:
        _MESHES.move_to_end(key)
    return hit


class _StaticBox:
    """A fixed box (world) with a cheap lower bound of its distance to spheres."""

    def __init__(self, T_world_box: np.ndarray, extents: np.ndarray):
        self.R, self.t = np.asarray(T_world_box[:3, :3], float), np.asarray(T_world_box[:3, 3], float)
        self.half = np.asarray(extents, float) / 2.0
        self.obj = fcl.CollisionObject(fcl.Box(*np.asarray(extents, float)), fcl.Transform(self.R, self.t))

    def lower_bound(self, centers: np.ndarray, radius: float) -> np.ndarray:
        local = np.abs((centers - self.t) @ self.R) - self.half
        return np.linalg.norm(np.maximum(local, 0.0), axis=-1) - radius


class _StaticCapsule:
    def __init__(self, a: np.ndarray, b: np.ndarray, radius: float):
        R, c, L = _capsule_transform(a, b)
        self.a, self.b, self.radius = np.asarray(a, float), np.asarray(b, float), float(radius)
        self.obj = fcl.CollisionObject(fcl.Capsule(radius, L), fcl.Transform(R, c))

    def lower_bound(self, centers: np.ndarray, radius: float) -> np.ndarray:
        d = self.b - self.a
        t = np.clip(((centers - self.a) @ d) / max(float(d @ d), 1e-18), 0.0, 1.0)
        return np.linalg.norm(centers - (self.a + t[..., None] * d), axis=-1) - self.radius - radius


@dataclass
class _Placement:
    """Every robot volume at N configurations: rotations (N, P, 3, 3), origins and bounding
    sphere centres (N, P, 3), radii (P,), columns named by `index`."""

    index: dict[str, int]
    R: np.ndarray
    t: np.ndarray
    center: np.ndarray
    radius: np.ndarray

    def set(self, obj: fcl.CollisionObject, name: str, k: int) -> None:
        c = self.index[name]
        obj.setTransform(fcl.Transform(self.R[k, c], self.t[k, c]))


_BOUND_SLACK_M = 1e-6  # bounding spheres are inflated by this much against rounding


@dataclass(frozen=True)
class _Bounds:
    """Pairs arranged for their lower bounds: columns, robot part columns and the other volumes."""

    box_cols: np.ndarray
    box_parts: np.ndarray
    box_R: np.ndarray
    box_t: np.ndarray
    box_half: np.ndarray
    cap_cols: np.ndarray
    cap_parts: np.ndarray
    cap_a: np.ndarray
    cap_d: np.ndarray
    cap_r: np.ndarray
    part_cols: np.ndarray
    part_a: np.ndarray
    part_b: np.ndarray
    part_b_half: np.ndarray  # half length of the other part's capsule axis (0: a sphere)
    part_b_r: np.ndarray  # its capsule radius (NaN: use its bounding sphere)


@dataclass
class CollisionScene:
    """Everything that can collide, placed in the world; `check(q)` and `hand_clearance(q)`.

    Pairs whose bounding spheres are provably apart (cheap numpy bounds) are never
    handed to fcl, so answers are exactly those of checking every pair.
    """

    T_world_base: np.ndarray
    T_flange_grasp: np.ndarray
    table_min: np.ndarray
    table_max: np.ndarray
    gripper: GripperModel = ROBOTIQ_2F85
    opening_m: float = 0.085
    hand: HandVolume | None = None
    held_vertices: np.ndarray | None = None
    held_faces: np.ndarray | None = None
    T_grasp_object: np.ndarray | None = None
    held_table_margin_m: float = 0.006

    def __post_init__(self) -> None:
        # distances between consecutive DH origins are constant: one capsule per link
        F0 = link_frames(np.zeros(6))
        self._links = []
        self._link_radius: dict[str, float] = {}
        self._link_segment: list[tuple[float, float]] = []  # (half length, radius) per link capsule
        C = []
        for k, (name, i, j, r, off) in enumerate(LINK_CAPSULES):
            if j != i + 1:
                raise ValueError(f"link capsule {name}: frames {i} -> {j} are not consecutive")
            L = float(np.linalg.norm(F0[j, :3, 3] - F0[i, :3, 3]))
            self._links.append((name, i, j, off, fcl.CollisionObject(fcl.Capsule(r, L))))
            self._link_radius[name] = L / 2.0 + r
            self._link_segment.append((L / 2.0, r))
            # the capsule axis runs along Rz(q) (a, 0, d) in frame i, i.e. Rx(alpha)^T (a, 0, d) in frame j
            u = np.array([UR5E_A[i], 0.0, UR5E_D[i]]) / L
            ca, sa = np.cos(UR5E_ALPHA[i]), np.sin(UR5E_ALPHA[i])
            Rx_T = np.array([[1.0, 0.0, 0.0], [0.0, ca, sa], [0.0, -sa, ca]])
            C.append(Rx_T @ min_rotation((0, 0, 1.0), u))
        self._link_C = np.array(C)
        self._link_offset = np.array([off for *_, off in LINK_CAPSULES], float)
        boxes = self.gripper.collision_boxes(self.opening_m)
        self._tool = {b.name: fcl.CollisionObject(fcl.Box(*b.extents)) for b in boxes}
        self._tool_radius = {b.name: 0.5 * float(np.linalg.norm(b.extents)) for b in boxes}
        self._box_centers: dict[float, np.ndarray] = {}
        names = [name for name, *_ in self._links] + list(self._tool)
        self._index = {n: c for c, n in enumerate(names)}
        self._index_held = {**self._index, "held_object": len(names)}
        self._radius = np.array([self._link_radius[n] for n, *_ in self._links]
                                + [self._tool_radius[n] for n in self._tool]) + _BOUND_SLACK_M
        self._radius_held = self._radius
        self._pair_cache: dict[tuple, tuple] = {}
        size = np.asarray(self.table_max, float) - np.asarray(self.table_min, float)
        center = (np.asarray(self.table_max, float) + np.asarray(self.table_min, float)) / 2.0
        self._table_box = _StaticBox(make_T(None, center), size)
        self._table = self._table_box.obj
        size_h = size.copy()
        size_h[2] -= 2 * self.held_table_margin_m
        self._table_for_held_box = _StaticBox(make_T(None, center), size_h)
        self._table_for_held = self._table_for_held_box.obj
        self._obstacles: list[tuple[str, fcl.CollisionObject]] = []
        self._obstacle_boxes: list[tuple[str, _StaticBox]] = []
        self._held = None
        self._held_volume: _MeshVolume | None = None
        if self.held_vertices is not None:
            self.set_held(self.held_vertices, self.held_faces, self.T_grasp_object)
        self.set_hand(self.hand)

    # ------------------------------------------------------------------ scene updates
    @property
    def has_receiver(self) -> bool:
        """Whether a receiver (hand volume or hand boxes) is in the scene."""
        return bool(self._hand_vols)

    def static_key(self) -> bytes:
        """What the robot can collide with apart from the receiver and the held object: robot base,
        gripper mount, table and fixed boxes (a key for answers that depend on nothing else)."""
        key = getattr(self, "_static_key", None)
        if key is None:
            parts = [self.T_world_base, self.T_flange_grasp, self.table_min, self.table_max,
                     *(np.concatenate([b.t, b.half, b.R.ravel()]) for _, b in self._obstacle_boxes)]
            key = self._static_key = hashlib.sha1(b"".join(np.ascontiguousarray(x, float).tobytes() for x in parts)
                                                  + self.gripper.name.encode()).digest()
        return key

    def set_hand(self, hand: HandVolume | None) -> None:
        self.hand = hand
        self._pair_cache = {}
        self._hand_objs: list[fcl.CollisionObject] = []
        self._hand_vols: list = []
        if hand is None:
            return
        bmin, bmax = np.asarray(hand.box_min), np.asarray(hand.box_max)
        T_hb = make_T(None, (bmin + bmax) / 2.0)
        box = _StaticBox(hand.T_world_hand @ T_hb, bmax - bmin)
        x = hand.T_world_hand[:3, 0]
        wrist = hand.T_world_hand[:3, 3] + x * bmin[0]
        elbow = wrist - x * hand.forearm_length_m
        arm = _StaticCapsule(elbow, wrist, hand.forearm_radius_m)
        self._hand_vols = [box, arm]
        self._hand_objs = [box.obj, arm.obj]

    def receiver_state(self) -> tuple:
        """The receiver as the scene holds it now (for `restore_receiver`)."""
        return self.hand, list(self._hand_vols), list(self._hand_objs)

    def restore_receiver(self, state: tuple) -> None:
        self.hand, vols, objs = state
        self._hand_vols, self._hand_objs = list(vols), list(objs)
        self._pair_cache = {}

    def set_hand_core(self, hand: HandVolume) -> None:
        """The part of the receiver no turn of the hand about its axis (the hand frame's X through
        the palm centre) moves: the forearm capsule and the widest capsule along the axis inside
        the hand box. A robot pose that collides with it (or comes closer than a clearance)
        does so at every turn of the hand."""
        self.set_hand(hand)
        bmin, bmax = np.asarray(hand.box_min, float), np.asarray(hand.box_max, float)
        r = float(min(-bmin[1], bmax[1], -bmin[2], bmax[2]))
        if r <= 0 or bmax[0] - bmin[0] <= 2 * r:  # the axis leaves the box: the forearm alone
            self._hand_vols, self._hand_objs = self._hand_vols[1:], self._hand_objs[1:]
            return
        T, x = hand.T_world_hand, hand.T_world_hand[:3, 0]
        core = _StaticCapsule(T[:3, 3] + x * (bmin[0] + r), T[:3, 3] + x * (bmax[0] - r), r)
        self._hand_vols[0], self._hand_objs[0] = core, core.obj
        self._pair_cache = {}

    def set_hand_boxes(self, boxes) -> None:
        """The receiver as a list of world boxes `(T_world_box 4x4, full extents (3,))` instead of a
        HandVolume (recorded trials that describe the hand by its palm and finger boxes)."""
        self.hand = None
        self._pair_cache = {}
        self._hand_vols = [_StaticBox(np.asarray(T, float), np.asarray(ext, float)) for T, ext in boxes]
        self._hand_objs = [b.obj for b in self._hand_vols]

    def add_box(self, name: str, box_min, box_max) -> None:
        """A fixed obstacle (world box) for the arm and gripper; the held object may rest on it."""
        lo, hi = np.asarray(box_min, float), np.asarray(box_max, float)
        b = _StaticBox(make_T(None, (lo + hi) / 2.0), hi - lo)
        self._obstacles.append((name, b.obj))
        self._obstacle_boxes.append((name, b))
        self._pair_cache = {}
        self._static_key = None

    def set_opening(self, opening_m: float) -> None:
        self.opening_m = float(opening_m)

    def set_held(self, vertices: np.ndarray | None, faces: np.ndarray | None, T_grasp_object: np.ndarray | None) -> None:
        self.held_vertices, self.held_faces, self.T_grasp_object = vertices, faces, T_grasp_object
        if vertices is None:
            self._held, self._held_volume = None, None
            return
        self._held_volume = mesh_volume(vertices, faces)
        self._held = fcl.CollisionObject(self._held_volume.geometry)
        self._radius_held = np.append(self._radius, self._held_volume.radius_m + _BOUND_SLACK_M)

    # ------------------------------------------------------------------ placement
    def _tool_box_centers(self) -> np.ndarray:
        c = self._box_centers.get(self.opening_m)
        if c is None:
            c = np.array([b.center for b in self.gripper.collision_boxes(self.opening_m)], float)
            self._box_centers[self.opening_m] = c
        return c

    def placement(self, Q: np.ndarray) -> _Placement:
        """Every robot volume (links, gripper boxes, held object) at configurations Q (N, 6)."""
        Q = np.asarray(Q, float).reshape(-1, 6)
        F = self.T_world_base @ link_frames(Q)  # (N, 7, 4, 4)
        n_links, n_tool = len(self._links), len(self._tool)
        held = self._held is not None
        P = n_links + n_tool + int(held)
        R = np.empty((len(Q), P, 3, 3))
        t = np.empty((len(Q), P, 3))
        R[:, :n_links] = F[:, 1:, :3, :3] @ self._link_C
        t[:, :n_links] = (F[:, :-1, :3, 3] + F[:, 1:, :3, 3]) / 2.0 + F[:, 1, None, :3, 2] * self._link_offset[:, None]
        T_wg = F[:, 6] @ self.T_flange_grasp
        R[:, n_links:n_links + n_tool] = T_wg[:, None, :3, :3]
        t[:, n_links:n_links + n_tool] = T_wg[:, None, :3, 3] + np.einsum("nij,bj->nbi", T_wg[:, :3, :3],
                                                                          self._tool_box_centers())
        center = t
        if held:
            T_wo = T_wg @ self.T_grasp_object
            R[:, -1], t[:, -1] = T_wo[:, :3, :3], T_wo[:, :3, 3]
            center = t.copy()
            center[:, -1] = T_wo[:, :3, 3] + T_wo[:, :3, :3] @ self._held_volume.center
        return _Placement(self._index_held if held else self._index, R, t, center,
                          self._radius_held if held else self._radius)

    def _objects(self) -> dict[str, fcl.CollisionObject]:
        out = {name: obj for name, *_, obj in self._links}
        out.update(self._tool)
        if self._held is not None:
            out["held_object"] = self._held
        return out

    def place(self, q: np.ndarray) -> dict[str, fcl.CollisionObject]:
        """Move every robot volume to configuration q; returns them by name."""
        P = self.placement(q)
        out = self._objects()
        for name, obj in out.items():
            P.set(obj, name, 0)
        return out

    # ------------------------------------------------------------------ queries
    @staticmethod
    def _collide(a: fcl.CollisionObject, b: fcl.CollisionObject) -> bool:
        return fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult()) > 0

    @staticmethod
    def _distance(a: fcl.CollisionObject, b: fcl.CollisionObject) -> float:
        res = fcl.DistanceResult()
        d = fcl.distance(a, b, fcl.DistanceRequest(), res)
        return float(d)

    def _pairs(self, hand_clearance_m: float, object_may_touch_hand: bool, held_clearance_m: float):
        """Every pair to test, in reporting order, and the same pairs grouped for the bounds.

        A pair is (part, other, threshold or None, label): `other` is a static volume or
        the name of a robot part; a threshold asks for a distance below it, None for
        contact. Built once per scene state and arguments.
        """
        held = self._held is not None
        key = (hand_clearance_m, object_may_touch_hand, held_clearance_m, held)
        hit = self._pair_cache.get(key)
        if hit is not None:
            return hit
        tool = list(self._tool)
        low = ("forearm", "wrist1", "wrist2", "wrist3", *tool)
        pairs: list[tuple] = [(n, self._table_box, None, f"{n}-table") for n in low]
        for oname, box in self._obstacle_boxes:
            pairs += [(n, box, None, f"{n}-{oname}") for n in low]
        if held:
            pairs.append(("held_object", self._table_for_held_box, None, "held_object-table"))
        # self-collision of the tool end with the arm's root
        for a in ("wrist3", *tool, *(["held_object"] if held else [])):
            pairs += [(a, b, None, f"{a}-{b}") for b in ("base", "upper_arm")]
        if held:
            pairs.append(("held_object", "forearm", None, "held_object-forearm"))
        if self._hand_vols:
            names = ("hand", "receiver_forearm") if self.hand is not None else tuple(
                f"hand_box{i}" for i in range(len(self._hand_vols)))
            # the held object is meant to reach the hand: it may not touch it before the
            # final approach, but the clearance rule is for the robot itself
            if held and not object_may_touch_hand:
                for h, hname in zip(self._hand_vols, names):
                    if held_clearance_m > 0:
                        pairs.append(("held_object", h, held_clearance_m, f"held_object-{hname}<{held_clearance_m:.3f}m"))
                    else:
                        pairs.append(("held_object", h, None, f"held_object-{hname}"))
            for p in ("upper_arm", "forearm", "wrist1", "wrist2", "wrist3", *tool):
                for h, hname in zip(self._hand_vols, names):
                    if hand_clearance_m > 0:
                        pairs.append((p, h, hand_clearance_m, f"{p}-{hname}<{hand_clearance_m:.3f}m"))
                    else:
                        pairs.append((p, h, None, f"{p}-{hname}"))
        thresholds = np.array([0.0 if th is None else th for _, _, th, _ in pairs])
        hit = (pairs, self._groups(pairs, held), thresholds)
        self._pair_cache[key] = hit
        return hit

    def _groups(self, pairs: list[tuple], held: bool) -> "_Bounds":
        """The pairs' lower bounds as three array computations: part-box, part-capsule, part-part."""
        index = self._index_held if held else self._index
        box, cap, part = [], [], []
        for c, (a, b, _, _) in enumerate(pairs):
            if isinstance(b, str):
                part.append((c, index[a], index[b]))
            elif isinstance(b, _StaticBox):
                box.append((c, index[a], b))
            else:
                cap.append((c, index[a], b))
        return _Bounds(
            box_cols=np.array([c for c, _, _ in box], int), box_parts=np.array([i for _, i, _ in box], int),
            box_R=np.array([b.R for *_, b in box]).reshape(-1, 3, 3), box_t=np.array([b.t for *_, b in box]).reshape(-1, 3),
            box_half=np.array([b.half for *_, b in box]).reshape(-1, 3),
            cap_cols=np.array([c for c, _, _ in cap], int), cap_parts=np.array([i for _, i, _ in cap], int),
            cap_a=np.array([b.a for *_, b in cap]).reshape(-1, 3), cap_d=np.array([b.b - b.a for *_, b in cap]).reshape(-1, 3),
            cap_r=np.array([b.radius for *_, b in cap], float),
            part_cols=np.array([c for c, _, _ in part], int), part_a=np.array([i for _, i, _ in part], int),
            part_b=np.array([j for *_, j in part], int),
            part_b_half=np.array([self._link_segment[j][0] if j < len(self._links) else 0.0 for *_, j in part], float),
            part_b_r=np.array([self._link_segment[j][1] + _BOUND_SLACK_M if j < len(self._links) else np.nan
                               for *_, j in part], float),
        )

    @staticmethod
    def _lower_bounds(P: _Placement, groups: "_Bounds", n_pairs: int) -> np.ndarray:
        """(N, pairs) lower bounds of each pair's distance at every configuration."""
        g = groups
        out = np.empty((len(P.t), n_pairs))
        if len(g.box_cols):
            local = np.abs(np.einsum("nbi,bij->nbj", P.center[:, g.box_parts] - g.box_t, g.box_R)) - g.box_half
            out[:, g.box_cols] = np.sqrt(np.sum(np.maximum(local, 0.0) ** 2, axis=-1)) - P.radius[g.box_parts]
        if len(g.cap_cols):
            c = P.center[:, g.cap_parts] - g.cap_a
            dd = np.maximum(np.sum(g.cap_d * g.cap_d, axis=-1), 1e-18)
            t = np.clip(np.sum(c * g.cap_d, axis=-1) / dd, 0.0, 1.0)
            e = c - t[..., None] * g.cap_d
            out[:, g.cap_cols] = np.sqrt(np.sum(e * e, axis=-1)) - g.cap_r - P.radius[g.cap_parts]
        if len(g.part_cols):
            # a sphere against the other part's axis segment (arm links are capsules), else its sphere
            m = P.center[:, g.part_b]
            u = P.R[:, g.part_b][..., 2]  # capsule axis (local z) in the world
            c = P.center[:, g.part_a] - m
            s = np.clip(np.sum(c * u, axis=-1), -g.part_b_half, g.part_b_half)
            e = c - s[..., None] * u
            r_b = np.where(np.isnan(g.part_b_r), P.radius[g.part_b], g.part_b_r)
            out[:, g.part_cols] = np.sqrt(np.sum(e * e, axis=-1)) - P.radius[g.part_a] - r_b
        return out

    def _hits(self, Q: np.ndarray, hand_clearance_m: float, object_may_touch_hand: bool,
              held_clearance_m: float, first_only: bool) -> list[list[str]]:
        P = self.placement(Q)
        pairs, groups, thresholds = self._pairs(hand_clearance_m, object_may_touch_hand, held_clearance_m)
        maybe = self._lower_bounds(P, groups, len(pairs)) < thresholds  # a pair can only hit where its bound allows
        objs = self._objects()
        out: list[list[str]] = []
        rows, cols = np.nonzero(maybe)
        todo: dict[int, list[int]] = {}
        for k, c in zip(rows.tolist(), cols.tolist()):
            todo.setdefault(k, []).append(c)
        for k in range(len(maybe)):
            hits: list[str] = []
            placed: set[str] = set()
            for c in todo.get(k, ()):
                a, b, th, label = pairs[c]
                for name in (a, b) if isinstance(b, str) else (a,):
                    if name not in placed:
                        P.set(objs[name], name, k)
                        placed.add(name)
                other = objs[b] if isinstance(b, str) else b.obj
                hit = self._distance(objs[a], other) < th if th is not None else self._collide(objs[a], other)
                if hit:
                    hits.append(label)
                    if first_only:
                        break
            out.append(hits)
        return out

    def collisions(
        self, q: np.ndarray, hand_clearance_m: float = 0.0, object_may_touch_hand: bool = False,
        held_clearance_m: float = 0.0,
    ) -> list[str]:
        """Names of the colliding pairs at q (empty list: collision-free).

        Arm and gripper must keep `hand_clearance_m` from the receiver; the held object
        `held_clearance_m` (0: no contact), unless `object_may_touch_hand`.
        """
        return self._hits(q, hand_clearance_m, object_may_touch_hand, held_clearance_m, False)[0]

    def is_valid(
        self, q: np.ndarray, hand_clearance_m: float = 0.0, object_may_touch_hand: bool = False,
        held_clearance_m: float = 0.0,
    ) -> bool:
        return not self._hits(q, hand_clearance_m, object_may_touch_hand, held_clearance_m, True)[0]

    def valid_many(
        self, Q: np.ndarray, hand_clearance_m: float = 0.0, object_may_touch_hand: bool = False,
        held_clearance_m: float = 0.0,
    ) -> np.ndarray:
        """`is_valid` at every configuration of Q (N, 6) -> (N,) bool, placed in one batch."""
        return np.array([not h for h in self._hits(Q, hand_clearance_m, object_may_touch_hand, held_clearance_m, True)],
                        bool)

    @property
    def tool_parts(self) -> tuple[str, ...]:
        return tuple(self._tool)

    def clearances(self, Q: np.ndarray, parts: tuple[str, ...] | None = None) -> np.ndarray:
        """`hand_clearance` at every configuration of Q (N, 6) -> (N,) metres.

        Exact: pairs are measured in the order of their lower bounds, and the search stops
        once no remaining pair can come closer than the nearest found (fcl reports any
        negative number for touching volumes, so every pair whose bound allows contact is
        measured).
        """
        Q = np.asarray(Q, float).reshape(-1, 6)
        if not self._hand_vols:
            return np.full(len(Q), np.inf)
        parts = self.tool_parts if parts is None else parts
        P = self.placement(Q)
        held = "held_object" in P.index
        key = ("clearances", tuple(parts), held)
        hit = self._pair_cache.get(key)
        if hit is None:
            pairs = [(p, h, None, "") for p in parts for h in self._hand_vols]
            hit = self._pair_cache[key] = (pairs, self._groups(pairs, held))
        pairs, groups = hit
        lb = self._lower_bounds(P, groups, len(pairs))
        objs = self._objects()
        out = np.empty(len(Q))
        order = np.argsort(lb, axis=1, kind="stable")
        for k in range(len(Q)):
            best = np.inf
            placed: set[str] = set()
            for c in order[k]:
                b = lb[k, c]
                if b > 0 and b >= best:
                    break
                p, h, _, _ = pairs[c]
                if p not in placed:
                    P.set(objs[p], p, k)
                    placed.add(p)
                best = min(best, self._distance(objs[p], h.obj))
            out[k] = best
        return out

    def hand_clearance(self, q: np.ndarray, parts: tuple[str, ...] | None = None) -> float:
        """Minimum distance (m) between robot parts (default: the gripper) and the receiver's hand and forearm."""
        if not self._hand_objs:
            return float("inf")
        return float(self.clearances(q, parts)[0])

    def held_object_touches_hand(self, q: np.ndarray) -> bool:
        return bool(self.held_object_touches_hand_many(q)[0])

    def held_object_touches_hand_many(self, Q: np.ndarray) -> np.ndarray:
        """Whether the held object touches the receiver's hand or forearm at each row of Q (N, 6) -> (N,) bool.

        Placed in one batch; fcl is asked only where a bounding sphere reaches a volume.
        """
        Q = np.asarray(Q, float).reshape(-1, 6)
        out = np.zeros(len(Q), bool)
        if self._held is None or not self._hand_vols:
            return out
        P = self.placement(Q)
        c = P.index["held_object"]
        lb = np.stack([h.lower_bound(P.center[:, c], P.radius[c]) for h in self._hand_vols], axis=1)  # (N, 2)
        for k in np.flatnonzero(np.min(lb, axis=1) <= 0).tolist():
            P.set(self._held, "held_object", k)
            out[k] = any(self._collide(self._held, h.obj) for h, b in zip(self._hand_vols, lb[k]) if b <= 0)
        return out

    def robot_parts(self, include_held: bool = False) -> tuple[str, ...]:
        """The robot's parts the hand clearance is measured from: arm links past the base, gripper (held object)."""
        parts = ("upper_arm", "forearm", "wrist1", "wrist2", "wrist3", *self.tool_parts)
        if include_held and self._held is not None:
            parts = parts + ("held_object",)
        return parts

    def robot_clearance(self, q: np.ndarray, include_held: bool = False) -> float:
        """Minimum distance between any arm link, gripper part (and the held object) and the receiver."""
        return self.hand_clearance(q, self.robot_parts(include_held))

    def robot_clearances(self, Q: np.ndarray, include_held: bool = False) -> np.ndarray:
        """`robot_clearance` at every row of Q (N, 6) -> (N,) metres, placed in one batch."""
        return self.clearances(Q, self.robot_parts(include_held))


def table_box(height_m: float, x_range: tuple[float, float], y_range: tuple[float, float], thickness_m: float):
    """World-frame min/max corners of the table top slab."""
    return (
        np.array([x_range[0], y_range[0], height_m - thickness_m]),
        np.array([x_range[1], y_range[1], height_m]),
    )
