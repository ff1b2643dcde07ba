"""Who moves where and when: routes, traffic signal and a small kinematic simulation.

Traffic keeps to the right. A fixed-time signal alternates north-south green (phase A)
and east-west green (phase B) with an all-red gap. Vehicles and cyclists enter at the far
end of an arm lane, stop at the stop line on red or while pedestrians are on a crosswalk
they must pass, queue behind their leader, slow down for turns, and leave along another
arm (straight, right turn from the outer lane, left turn from the inner lane).
Pedestrians, wheelchairs and strollers walk along sidewalks, wait at the kerb for their
walk phase (parallel to the green traffic) and cross on the zebras; a fraction arrive in
groups that share a ``group_id`` ([P] Sec. V-A: people walking together may be detected
as one object and are counted as one pedestrian; a group is one arrival of the pedestrian
rate). Arrivals are Poisson per class, simulated from a pre-roll before frame 0 so that
the scene is already populated; how long an actor had already stood still when the clip
begins is kept (:attr:`Track.still_before_s`) for its waiting time. Everything is drawn
from one ``numpy.random.Generator`` (deterministic). Behaviour rules are RECON.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from omnibench.clips.motion import ground_motion_state
from omnibench.clips.synth.actors import (
    ActorBody,
    make_cyclist,
    make_pedestrian,
    make_vehicle,
    make_wheeled,
)
from omnibench.clips.synth.layout import Intersection
from omnibench.clips.synth.paths import Path2D, bezier
from omnibench.clips.synth.spec import TrafficSpec

ARMS: dict[str, tuple[float, float]] = {"S": (0.0, -1.0), "N": (0.0, 1.0), "W": (-1.0, 0.0), "E": (1.0, 0.0)}
PREROLL_S = 90.0
#: Vehicles and cyclists enter and leave this far from the centre (beyond it they would be
#: ignored by the ground truth anyway: ``SceneSpec.annotate_max_m``).
SPAWN_DISTANCE_M = 75.0
_ACCEL, _BRAKE, _TURN_SPEED, _MIN_GAP, _YIELD_S = 2.0, 3.5, 5.5, 2.0, 10.0


@dataclass
class Track:
    """One actor's life: identity, body and its ground pose at every frame it exists.

    ``x``, ``z`` and ``heading`` hold one value per frame from :attr:`first_frame`;
    ``still_before_s`` is how long the actor had stood still just before its first frame
    (simulated before the clip began; 0 for actors placed by hand).
    """

    track_id: int
    body: ActorBody
    group_id: int | None
    first_frame: int
    x: np.ndarray
    z: np.ndarray
    heading: np.ndarray
    still_before_s: float = 0.0
    _motion: dict[float, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, init=False, repr=False,
                                                                compare=False)

    def motion_state(self, fps: float) -> tuple[np.ndarray, np.ndarray]:
        """``(moving, waiting_s)`` per frame by the ground rule of :mod:`omnibench.clips.motion` (cached)."""
        state = self._motion.get(fps)
        if state is None:
            state = self._motion[fps] = ground_motion_state(self.x, self.z, fps, self.still_before_s)
        return state

    @property
    def last_frame(self) -> int:
        """Last frame index (inclusive) of the actor."""
        return self.first_frame + len(self.x) - 1


class Signal:
    """Fixed-time two-phase traffic signal: ``A`` = north-south green, ``B`` = east-west green."""

    def __init__(self, green_s: float, all_red_s: float, offset_s: float) -> None:
        self.green, self.all_red, self.offset = green_s, all_red_s, offset_s
        self.cycle = 2.0 * (green_s + all_red_s)

    def phase(self, t: float) -> tuple[str | None, float]:
        """Green phase at time ``t`` (None during all-red) and the seconds since it turned green."""
        c = (t + self.offset) % self.cycle
        if c < self.green:
            return "A", c
        half = self.green + self.all_red
        if half <= c < half + self.green:
            return "B", c - half
        return None, 0.0


def road_phase(arm: str) -> str:
    """Phase in which traffic from ``arm`` has green (and pedestrians cross the other road)."""
    return "A" if arm in ("S", "N") else "B"


@dataclass
class _Route:
    path: Path2D
    phase: str
    s_stop: float
    s_exit: float
    crosswalks: tuple[str, ...]
    turn: tuple[float, float] | None
    key: str


@dataclass
class _Mover:
    body: ActorBody
    route: _Route
    spawn_t: float
    s: float = 0.0
    v: float = 0.0
    active: bool = False
    done: bool = False
    steps: list[int] = field(default_factory=list)
    s_log: list[float] = field(default_factory=list)


@dataclass
class _Walk:
    path: Path2D
    waits: list[tuple[float, str, float]]  # (arc length, crosswalk arm, crossing length)


class TrafficModel:
    """Draw and simulate all actors of a clip.

    Parameters
    ----------
    site : Intersection
        The layout (lanes, crosswalks, stop lines).
    spec : TrafficSpec
        Rates, mix and signal timing.
    rng : numpy.random.Generator
        The clip's random stream.
    """

    def __init__(self, site: Intersection, spec: TrafficSpec, rng: np.random.Generator) -> None:
        self.site, self.spec, self.rng = site, spec, rng
        self.signal = Signal(spec.green_s, spec.all_red_s, float(rng.uniform(0, 2 * (spec.green_s + spec.all_red_s))))

    # -- routes ------------------------------------------------------------------------
    def _lane_route(self, arm: str, offset: float, turn: str, key: str) -> _Route:
        site = self.site
        a = np.array(ARMS[arm])
        f = -a
        r = np.array((f[1], -f[0]))
        hw, length = site.half_width, min(site.arm_length, SPAWN_DISTANCE_M)
        start, entry = a * length + offset * r, a * hw + offset * r
        if turn == "straight":
            exit_pt, end, exit_arm, pts = -a * hw + offset * r, -a * length + offset * r, _arm_of(-a), None
        else:
            side = r if turn == "right" else -r
            exit_offset = site.spec.lane_width_m * 0.5 if turn == "right" and offset > site.spec.lane_width_m else offset
            exit_pt = side * hw + (-f if turn == "right" else f) * exit_offset
            control = entry + f * (np.dot(exit_pt - entry, f))
            pts = bezier(entry, control, exit_pt)
            end = side * length + (-f if turn == "right" else f) * exit_offset
            exit_arm = _arm_of(side)
        points = [start, entry] + ([] if pts is None else list(pts[1:-1])) + [exit_pt, end]
        path = Path2D(np.array(points))
        s_entry = float(np.linalg.norm(entry - start))
        s_stop = length - site.stop_line
        s_exit = path.arc_length_of(len(path.points) - 2)
        turn_span = None if turn == "straight" else (s_entry, s_exit)
        return _Route(path, road_phase(arm), s_stop, s_exit, (arm, exit_arm), turn_span, key)

    def _vehicle_route(self, arm: str, cyclist: bool) -> _Route:
        lw, lanes = self.site.spec.lane_width_m, self.site.spec.lanes_per_direction
        if cyclist:
            offset = self.site.half_width - 0.6
            turn = "right" if self.rng.random() < 0.3 else "straight"
            return self._lane_route(arm, offset, turn, f"{arm}-bike")
        lane = int(self.rng.integers(lanes))
        offset = (lane + 0.5) * lw
        u = self.rng.random()
        if lane == lanes - 1 and u < 0.3:
            turn = "right"
        elif lane == 0 and u < 0.3:
            turn = "left"
        else:
            turn = "straight"
        return self._lane_route(arm, offset, turn, f"{arm}-{lane}")

    def _walk_route(self, jitter: np.ndarray) -> _Walk:
        """Sidewalk route: arm → corner → 0..2 crosswalks → corner → arm, offset by ``jitter``."""
        rng, site = self.rng, self.site
        c = site.half_width + site.spec.sidewalk_m / 2
        corner = np.array((rng.choice((-1.0, 1.0)), rng.choice((-1.0, 1.0))))
        along_x = bool(rng.random() < 0.5)
        r0 = float(rng.uniform(c + 2.0, 32.0))
        start = np.array((corner[0] * r0, corner[1] * c)) if along_x else np.array((corner[0] * c, corner[1] * r0))
        points = [start, corner * c]
        waits: list[tuple[float, str, float]] = []
        n_cross = int(rng.choice((0, 1, 2), p=(0.3, 0.5, 0.2)))
        last_axis = None
        for _ in range(n_cross):
            axis = int(rng.integers(2)) if last_axis is None else 1 - last_axis
            nxt = corner.copy()
            nxt[axis] = -nxt[axis]
            # crossing along x crosses the north-south road on the arm at corner z; along z the east-west road
            arm = ("N" if corner[1] > 0 else "S") if axis == 0 else ("E" if corner[0] > 0 else "W")
            waits.append((_length(points), arm, 2 * c))
            points.append(nxt * c)
            corner, last_axis = nxt, axis
        leave_x = (not along_x) if n_cross == 0 else bool(rng.random() < 0.5)
        r1 = float(rng.uniform(c + 2.0, 32.0))
        end = np.array((corner[0] * r1, corner[1] * c)) if leave_x else np.array((corner[0] * c, corner[1] * r1))
        points.append(end)
        return _Walk(Path2D(np.array(points) + jitter), waits)

    # -- arrivals ----------------------------------------------------------------------
    def _arrivals(self, per_min: float, seconds: float) -> np.ndarray:
        span = seconds + PREROLL_S
        n = int(self.rng.poisson(per_min * span / 60.0))
        return np.sort(self.rng.uniform(-PREROLL_S, seconds, n))

    def simulate(self, seconds: float, fps: float) -> list[Track]:
        """Draw arrivals and simulate them; return the tracks that exist in frames ``[0, seconds·fps)``."""
        spec, rng = self.spec, self.rng
        dt = 1.0 / fps
        k0 = -int(round(PREROLL_S * fps))
        n_frames = int(round(seconds * fps))
        walkers: list[tuple[ActorBody, _Walk, float, int | None]] = []
        group_counter = 0
        for cls, rate in (("pedestrian", spec.pedestrians_per_min), ("wheelchair", spec.wheelchairs_per_min)):
            for t in self._arrivals(rate, seconds):
                if cls == "pedestrian" and rng.random() < spec.group_fraction:
                    group_counter += 1
                    size = int(rng.integers(2, 5))
                    speed = float(rng.uniform(1.2, 1.6))
                    walk = self._walk_route(rng.uniform(-0.6, 0.6, 2))
                    for m in range(size):
                        member = _Walk(Path2D(walk.path.points + rng.uniform(-0.4, 0.4, 2)), walk.waits)
                        walkers.append((make_pedestrian(rng, speed), member, float(t) + m * float(rng.uniform(0.3, 0.9)),
                                        group_counter))
                    continue
                if cls == "pedestrian":
                    body = make_pedestrian(rng)
                else:
                    body = make_wheeled(rng, "stroller" if rng.random() < spec.stroller_fraction else "wheelchair")
                walkers.append((body, self._walk_route(rng.uniform(-1.0, 1.0, 2)), float(t), None))
        movers: list[_Mover] = []
        for cls, rate in (("vehicle", spec.vehicles_per_min), ("cyclist", spec.cyclists_per_min)):
            for t in self._arrivals(rate, seconds):
                arm = str(rng.choice(list(ARMS)))
                if cls == "vehicle":
                    u = rng.random()
                    sub = "bus" if u < spec.bus_fraction else "van" if u < spec.bus_fraction + spec.van_fraction else "car"
                    body = make_vehicle(rng, sub, spec.max_vehicle_kmh)
                else:
                    body = make_cyclist(rng)
                movers.append(_Mover(body, self._vehicle_route(arm, cls == "cyclist"), float(t)))
        steps = range(k0, n_frames)
        walk_logs, occupied = self._walk(walkers, steps, dt)
        self._drive(movers, steps, dt, occupied)
        tracks: list[Track] = []
        next_id = 1
        order = sorted(
            [(w[2], "w", i) for i, w in enumerate(walkers)] + [(m.spawn_t, "m", i) for i, m in enumerate(movers)])
        for _, kind, i in order:
            if kind == "w":
                body, walk, _, gid = walkers[i]
                ks, ss = walk_logs[i]
                path = walk.path
            else:
                mv = movers[i]
                body, gid, ks, ss, path = mv.body, None, mv.steps, mv.s_log, mv.route.path
            track = _to_track(next_id, body, gid, path, np.asarray(ks, np.int64), np.asarray(ss), n_frames, fps)
            if track is not None:
                tracks.append(track)
                next_id += 1
        return tracks

    # -- simulation --------------------------------------------------------------------
    def _walk(self, walkers: list[tuple[ActorBody, _Walk, float, int | None]], steps: range, dt: float
              ) -> tuple[list[tuple[list[int], list[float]]], dict[str, np.ndarray]]:
        k0 = steps.start
        occupied = {arm: np.zeros(len(steps), bool) for arm in ARMS}
        logs: list[tuple[list[int], list[float]]] = []
        for body, walk, spawn_t, _ in walkers:
            ks: list[int] = []
            ss: list[float] = []
            s, wait_index = 0.0, 0
            for k in steps:
                t = k * dt
                if t < spawn_t:
                    continue
                step = body.speed * dt
                if wait_index < len(walk.waits):
                    s_wait, arm, cross_len = walk.waits[wait_index]
                    if s + step >= s_wait:
                        if s <= s_wait + 1e-9:
                            phase, since = self.signal.phase(t)
                            walk_phase = "B" if arm in ("S", "N") else "A"
                            if phase == walk_phase and since <= self.signal.green - 0.5 * cross_len / body.speed:
                                wait_index += 1
                            else:
                                step = max(0.0, s_wait - s)
                        else:
                            wait_index += 1
                s += step
                for s_w, arm, cross_len in walk.waits:
                    if s_w + 1e-6 < s <= s_w + cross_len + 0.5:  # stepped onto the zebra (not waiting)
                        occupied[arm][k - k0] = True
                ks.append(k)
                ss.append(s)
                if s >= walk.path.length:
                    break
            logs.append((ks, ss))
        return logs, occupied

    def _drive(self, movers: list[_Mover], steps: range, dt: float, occupied: dict[str, np.ndarray]) -> None:
        k0 = steps.start
        lanes: dict[str, list[_Mover]] = {}
        for m in sorted(movers, key=lambda m: m.spawn_t):
            lanes.setdefault(m.route.key, []).append(m)
        for k in steps:
            t = k * dt
            phase, since = self.signal.phase(t)
            for queue in lanes.values():
                leader: _Mover | None = None
                for m in queue:
                    if m.done:
                        continue
                    if not m.active:
                        if t < m.spawn_t or (leader is not None and leader.s - _half(leader) < _half(m) * 2 + 8.0):
                            break
                        m.active, m.v = True, m.body.speed
                    self._advance_mover(m, leader, phase, since, occupied, k - k0, dt)
                    m.steps.append(k)
                    m.s_log.append(m.s)
                    if m.s >= m.route.path.length:
                        m.done = True
                    else:
                        leader = m

    def _advance_mover(self, m: _Mover, leader: _Mover | None, phase: str | None, since: float,
                       occupied: dict[str, np.ndarray], step_index: int, dt: float) -> None:
        """One time step of a vehicle or cyclist: cruise, turn speed, stop line, signal, crosswalks, leader.

        Turning traffic yields to pedestrians on the crosswalk it turns across only for the
        first :data:`_YIELD_S` seconds of its green (pedestrians walk at the start of the phase).
        """
        route = m.route
        half = _half(m)
        front = m.s + half
        limit = m.body.speed
        if route.turn is not None and m.s < route.turn[1]:
            limit = min(limit, float(np.sqrt(_TURN_SPEED**2 + 2 * _BRAKE * max(0.0, route.turn[0] - front))))
        if front < route.s_stop:
            approach, exit_arm = route.crosswalks
            clear = (phase == route.phase and not occupied[approach][step_index]
                     and not (occupied[exit_arm][step_index] and since < _YIELD_S))
            gap = route.s_stop - front - 0.3
            cannot_stop = gap > 0 and m.v**2 / (2 * gap) > 7.0
            if not clear and not cannot_stop:
                limit = min(limit, float(np.sqrt(2 * _BRAKE * max(0.0, gap))))
        if leader is not None and (leader.route.path is route.path or leader.s < leader.route.s_exit):
            gap = leader.s - _half(leader) - front - _MIN_GAP
            limit = min(limit, float(np.sqrt(max(0.0, leader.v**2 + 2 * _BRAKE * gap))) if gap > 0 else 0.0)
        v = max(0.0, min(m.v + _ACCEL * dt, limit))
        s = m.s + v * dt
        if leader is not None and (leader.route.path is route.path or leader.s < leader.route.s_exit):
            s = min(s, max(m.s, leader.s - _half(leader) - half - 1.0))
            v = (s - m.s) / dt
        m.s, m.v = s, v


def _half(m: _Mover) -> float:
    f0, f1, *_ = m.body.shape.bounds
    return 0.5 * (f1 - f0)


def _arm_of(direction: np.ndarray) -> str:
    for name, vec in ARMS.items():
        if np.allclose(direction, vec):
            return name
    raise ValueError(f"not an arm direction: {direction}")


def _length(points: list[np.ndarray]) -> float:
    return float(sum(np.linalg.norm(b - a) for a, b in zip(points[:-1], points[1:], strict=True)))


def _to_track(track_id: int, body: ActorBody, group_id: int | None, path: Path2D, ks: np.ndarray, ss: np.ndarray,
              n_frames: int, fps: float) -> Track | None:
    """The part of a simulated life inside frames ``[0, n_frames)``, with the stand-still time before it."""
    keep = (ks >= 0) & (ks < n_frames)
    if not keep.any():
        return None
    first = int(np.argmax(keep))
    still_before = 0.0
    if first > 0:  # the actor lived in the pre-roll: how long had it stood when the clip began?
        full = path.position(ss[:first + 1])
        moving, waiting = ground_motion_state(full[:, 0], full[:, 1], fps)
        still_before = 0.0 if moving[first] else max(0.0, float(waiting[first]) - 1.0 / fps)
    ks, ss = ks[keep], ss[keep]
    pos = path.position(ss)
    heading = path.heading(ss)
    return Track(track_id, body, group_id, int(ks[0]), pos[:, 0], pos[:, 1], heading, still_before)
