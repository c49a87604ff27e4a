"""Pinball (Konidaris and Barto 2009), the paper's counter-example domain, on pymunk.

The environment of the pinball domain, a leaf (it imports no other part of the package
than :mod:`hirl.validation`):

- :func:`read_config` / :func:`parse_config`: our reader of the RLPy table format;
  the ``pinball_simple_single`` table ships in ``hirl/domains/pinball/data``.
- :class:`PinballEnv`: the registered environment (``hirl/Pinball-v0``).
- :func:`draw_table`: the table on a matplotlib Axes, for figures.
- :func:`polygon_distance`: the distance of points to the nearest polygon.
- :class:`PinballSimulator`: the batch-domain protocol of :mod:`hirl.discretize`.

The demonstrator is :mod:`hirl.domains.pinball.expert`; the cells and features are
:mod:`hirl.domains.pinball.features`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from importlib import resources

import gymnasium as gym
import numpy as np
import pymunk
from gymnasium import spaces

from ...validation import check_reset_options

__all__ = [
    "PinballConfig",
    "PinballEnv",
    "PinballSimulator",
    "read_config",
    "parse_config",
    "triangulate",
    "draw_table",
    "polygon_distance",
    "ACTIONS",
    "IMPULSE",
    "DRAG",
    "MAX_VELOCITY",
    "NOISE",
    "MAX_STEPS",
    "DEFAULT_CONFIG",
]

#: Name of the packaged table (``hirl/domains/pinball/data/<name>.cfg``).
DEFAULT_CONFIG = "pinball_simple_single"
#: Velocity change of one push [velocity units per step]: the original's 1/5.
IMPULSE = 0.2
#: Velocity change of each action: push +x, -x, +y, -y, none.
ACTIONS = IMPULSE * np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [0, 0]], dtype=np.float64)
#: Factor applied to the velocity after every step (the original's drag).
DRAG = 0.995
#: Each velocity component is clipped to [-MAX_VELOCITY, MAX_VELOCITY].
MAX_VELOCITY = 2.0
#: Default probability that the chosen action is replaced by a uniformly random one (RLPy's 0.1).
NOISE = 0.1
#: Episode cap [steps].
MAX_STEPS = 1000
#: Largest distance the ball travels in one physics substep, in ball radii.
#: pymunk detects contacts only at substep ends (no continuous collision
#: detection); to cross the thinnest wall (0.01) the centre would have to pass
#: 0.01 + 2 * 0.02 of overlap, i.e. 10 substeps of 0.005, and the first one
#: already bounces it, so it cannot tunnel; it overlaps by at most ~0.005.
MAX_SUBSTEP_RADII = 0.25
#: Fewest physics substeps per step. pymunk moves the ball before it resolves a
#: contact, so a bounce is only integrated by the substeps after it; with one
#: substep a ball pushed against a wall would ratchet into it.
MIN_SUBSTEPS = 4


# --- the table file -------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class PinballConfig:
    """A Pinball table.

    Attributes
    ----------
    ball_radius : ball radius [table units; the table is the unit square].
    target : (2,) centre of the target; target_radius : its radius.
    starts : (k, 2) start positions (the environment uses the first, like RLPy).
    polygons : tuple of (n_i, 2) vertex arrays in file order; the first four are
        the borders, the rest the obstacles (which may be non-convex).
    """

    ball_radius: float
    target: np.ndarray
    target_radius: float
    starts: np.ndarray
    polygons: tuple

    N_BORDERS = 4

    @property
    def start(self) -> np.ndarray:
        return self.starts[0]

    @property
    def borders(self) -> tuple:
        return self.polygons[: self.N_BORDERS]

    @property
    def obstacles(self) -> tuple:
        return self.polygons[self.N_BORDERS:]


def parse_config(text: str, source: str = "<string>") -> PinballConfig:
    """Parse the RLPy Pinball table format (restated in the header of the packaged file).

    One item a line: ``ball R``, ``target X Y R``, ``start X Y [X Y ...]``,
    ``polygon X1 Y1 X2 Y2 X3 Y3 ...``; blank lines and ``#`` comments are
    ignored. ``ball`` and ``target`` appear once, ``start`` at least once.
    Malformed lines raise ``ValueError`` naming the source and line number.
    """
    ball = target = None
    starts, polygons = [], []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        tokens = raw.split("#", 1)[0].split()
        if not tokens:
            continue
        where = f"{source}, line {lineno}"
        key, args = tokens[0], tokens[1:]
        try:
            values = [float(t) for t in args]
        except ValueError:
            raise ValueError(f"{where}: '{key}' expects numbers, got {' '.join(args)!r}") from None
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"{where}: '{key}' has a non-finite number")
        if key == "ball":
            if len(values) != 1 or values[0] <= 0:
                raise ValueError(f"{where}: 'ball' expects one positive radius, got {args}")
            if ball is not None:
                raise ValueError(f"{where}: 'ball' given twice")
            ball = values[0]
        elif key == "target":
            if len(values) != 3 or values[2] <= 0:
                raise ValueError(f"{where}: 'target' expects X Y RADIUS with RADIUS > 0, got {args}")
            if target is not None:
                raise ValueError(f"{where}: 'target' given twice")
            target = values
        elif key == "start":
            if len(values) < 2 or len(values) % 2:
                raise ValueError(f"{where}: 'start' expects X Y pairs, got {len(values)} numbers")
            starts.extend(zip(values[0::2], values[1::2]))
        elif key == "polygon":
            if len(values) < 6 or len(values) % 2:
                raise ValueError(f"{where}: 'polygon' expects at least 3 X Y vertices "
                                 f"(an even count >= 6 of numbers), got {len(values)} numbers")
            polygons.append(np.array(values, dtype=np.float64).reshape(-1, 2))
        else:
            raise ValueError(f"{where}: unknown item {key!r}; expected ball, target, start or polygon")
    missing = [k for k, v in (("ball", ball), ("target", target), ("start", starts or None)) if v is None]
    if missing:
        raise ValueError(f"{source}: missing {', '.join(repr(m) for m in missing)} line(s)")
    return PinballConfig(
        ball_radius=float(ball),
        target=np.array(target[:2], dtype=np.float64),
        target_radius=float(target[2]),
        starts=np.array(starts, dtype=np.float64),
        polygons=tuple(polygons),
    )


def read_config(path=None) -> PinballConfig:
    """Read a table file; ``None`` (default) reads the packaged ``pinball_simple_single``."""
    if path is None:
        res = resources.files("hirl.domains.pinball") / "data" / (DEFAULT_CONFIG + ".cfg")
        return parse_config(res.read_text(encoding="utf-8"), source=DEFAULT_CONFIG + ".cfg")
    with open(os.fspath(path), encoding="utf-8") as fh:
        return parse_config(fh.read(), source=os.fspath(path))


def _signed_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def triangulate(polygon) -> list[np.ndarray]:
    """Split a simple polygon into convex pieces: itself if convex, else ear-clipped triangles.

    Every piece is counter-clockwise and only joins original vertices, so no
    seam ends in the middle of an edge (a ball rolling along an edge never
    meets an internal corner; pymunk's ``convex_decomposition`` adds such
    points). Raises ``ValueError`` for a degenerate or self-intersecting polygon.
    """
    p = np.asarray(polygon, dtype=np.float64)
    if _signed_area(p) < 0:
        p = p[::-1]
    # drop repeated and collinear vertices: they make zero-area ears
    keep = [i for i in range(len(p))
            if abs(_cross(p[i - 1], p[i], p[(i + 1) % len(p)])) > 1e-12]
    p = p[keep]
    if len(p) < 3 or _signed_area(p) <= 1e-12:
        raise ValueError("polygon is degenerate (zero area)")
    n = len(p)
    for i in range(n):  # a simple polygon: no two non-adjacent edges meet
        for j in range(i + 2, n):
            if (j + 1) % n != i and _segments_intersect(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]):
                raise ValueError(f"polygon is self-intersecting (edges {i} and {j} cross)")
    if all(_cross(p[i - 1], p[i], p[(i + 1) % n]) > 0 for i in range(n)):
        return [p.copy()]
    idx = list(range(n))
    tris = []
    while len(idx) > 3:
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = p[i0], p[i1], p[i2]
            if _cross(a, b, c) <= 0:
                continue  # reflex corner: not an ear
            inside = any(
                _cross(a, b, p[j]) >= 0 and _cross(b, c, p[j]) >= 0 and _cross(c, a, p[j]) >= 0
                for j in idx if j not in (i0, i1, i2))
            if not inside:
                tris.append(np.array([a, b, c]))
                del idx[k]
                break
        else:
            raise ValueError("polygon could not be triangulated (is it self-intersecting?)")
    tris.append(p[idx].copy())
    return tris


def _segments_intersect(a, b, c, d) -> bool:
    d1, d2 = _cross(c, d, a), _cross(c, d, b)
    d3, d4 = _cross(a, b, c), _cross(a, b, d)
    if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and 0 not in (d1, d2, d3, d4):
        return True

    def on(p, q, r):  # r on segment pq, given collinear
        return min(p[0], q[0]) <= r[0] <= max(p[0], q[0]) and min(p[1], q[1]) <= r[1] <= max(p[1], q[1])
    return ((d1 == 0 and on(c, d, a)) or (d2 == 0 and on(c, d, b))
            or (d3 == 0 and on(a, b, c)) or (d4 == 0 and on(a, b, d)))


# --- the environment ------------------------------------------------------------

def _check_unit(name, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) or not np.isfinite(value):
        raise ValueError(f"{name} must be a finite number in [0, 1], got {value!r}")
    if not (0.0 <= value <= 1.0):
        raise ValueError(f"{name} must lie in [0, 1], got {value}")
    return float(value)


def _in_target(config: PinballConfig, p) -> bool:
    tx, ty = config.target
    return (p.x - tx) ** 2 + (p.y - ty) ** 2 < config.target_radius ** 2


def _advance(space, body, config: PinballConfig, state, a: int, dt: float, max_substep: float):
    """One step of the ball ``body`` (already placed at ``state``) under executed action ``a``.

    Returns ``(next_state (4,), reached, collision)``; see :class:`PinballEnv`
    ("Transition"). Shared by the environment and :class:`PinballSimulator`, so the
    two integrate exactly the same way.
    """
    vx = min(max(state[2] + ACTIONS[a, 0], -MAX_VELOCITY), MAX_VELOCITY)
    vy = min(max(state[3] + ACTIONS[a, 1], -MAX_VELOCITY), MAX_VELOCITY)
    body.velocity = (vx, vy)
    n = max(MIN_SUBSTEPS, math.ceil(math.hypot(vx, vy) * dt / max_substep))
    h = dt / n
    reached = False
    for k in range(n + 1):
        v0 = body.velocity
        space.step(h)
        if _in_target(config, body.position):
            reached = True
            break
        if k == n - 1 and body.velocity == v0:
            break
        # else the ball bounced in the last substep: move it once more, as
        # RLPy does, or the next push could cancel the unintegrated bounce
    v = body.velocity
    collision = (v.x - vx) ** 2 + (v.y - vy) ** 2 > 1e-18
    vx = min(max(v.x * DRAG, -MAX_VELOCITY), MAX_VELOCITY)
    vy = min(max(v.y * DRAG, -MAX_VELOCITY), MAX_VELOCITY)
    body.velocity = (vx, vy)
    p = body.position
    nxt = np.array([min(max(p.x, 0.0), 1.0), min(max(p.y, 0.0), 1.0), vx, vy])
    return nxt, reached, collision


class PinballEnv(gym.Env):
    """
    ## Description
    Konidaris and Barto's Pinball: a ball on a tilting table must be steered
    around polygonal obstacles into a target hole. The ball bounces off the
    borders and obstacles with perfectly elastic, frictionless collisions. The
    table is RLPy's ``pinball_simple_single`` (the HIRL paper's Pinball domain):
    ball radius 0.02, start (0.2, 0.9), target (0.9, 0.2) of radius 0.04, 4 border
    and 6 obstacle polygons in the unit square. The paper uses it as a
    counter-example: every collision starts a new linear regime, so HIRL's
    segmentation over-segments.

    The physics is a pymunk (Chipmunk2D) space: the ball is a circle of
    infinite moment of inertia, the obstacles are static convex pieces
    (non-convex polygons are ear-clipped by :func:`triangulate`), elasticity
    1 and friction 0 on every shape. **This is not the original's integrator**:
    RLPy moves the ball in 20 fixed substeps and reflects the velocity about
    the edge it detects, with its own rules for corners and double contacts;
    pymunk resolves contacts with impulses. Free flight, drag and pushes are
    the original's, and a bounce off the middle of an edge is a mirror
    reflection in both, but the contact is found at a different instant, and
    hits on corners or on several shapes at once follow different rules: a
    pymunk table will not match the original's trajectories bit for bit.
    Pictures (:meth:`render`, :func:`draw_table`) put y downwards, as RLPy's
    viewer did.

    ## Action Space
    | Num | Action | Velocity change |
    |-----|--------|-----------------|
    | 0 | push +x | (+0.2, 0) |
    | 1 | push -x | (-0.2, 0) |
    | 2 | push +y | (0, +0.2) |
    | 3 | push -y | (0, -0.2) |
    | 4 | none | (0, 0) |

    The push is the original's impulse of 1/5 velocity unit, applied once at
    the start of the step. RLPy numbers the same actions 0 +x, 1 +y, 2 -x, 3 -y,
    4 none. **Noise**: with probability ``noise`` (default 0.1, RLPy's) the
    chosen action is replaced by one drawn uniformly from the five, as in RLPy.

    ## Observation Space
    | Num | Observation | Min | Max |
    |-----|-------------|-----|-----|
    | 0 | x | 0 | 1 |
    | 1 | y | 0 | 1 |
    | 2 | xdot | -2 | 2 |
    | 3 | ydot | -2 | 2 |

    Velocities are in the original's units: one step moves the ball by
    ``velocity * ball_radius`` (so one step lasts ``ball_radius`` = 0.02 time
    units). ``info["collision"]`` says whether the ball hit anything during the
    step (its velocity changed other than by the push and the drag).

    ## Transition
    Each step starts from the observed state: the ball re-enters the pymunk
    space there, so no cached contact impulse of the last step carries over and
    the next state depends only on (x, y, xdot, ydot) and the action (the
    system is Markov in its observation, which :class:`PinballSimulator` and the
    tabular models rely on). Then: (noise) -> add the push, clip each velocity component to
    [-2, 2] -> advance the pymunk space by ``ball_radius`` in
    ``max(4, ceil(speed / 0.25))`` equal substeps (the ball travels at most a
    quarter of its radius per substep, so it cannot tunnel through the
    0.01-thick borders; it overlaps a wall by at most about that much), plus
    one more substep if it bounced in the last one (as RLPy does), stopping
    as soon as the centre is inside the target -> multiply the velocity by
    the drag 0.995 -> clip again to [-2, 2] (a reflection can rotate a
    clipped velocity out of the box; RLPy does not clip there).

    ## Rewards
    ``goal_reward`` (default 1) on reaching the target, else ``thrust_reward``
    (default 0) after a push or ``step_reward`` (default 0) after "none". With
    the defaults the return is the success indicator and its expectation the
    success probability, which is what the paper's Table 2 reports (values in
    [0, 1]). RLPy's own scheme is ``goal_reward=10000, step_reward=-1,
    thrust_reward=-5``. The executed (post-noise) action decides the cost, as in RLPy.

    ## Starting State
    The table's first start position, at rest. ``options={"state": (x, y,
    xdot, ydot)}`` starts elsewhere (the ball must not overlap a polygon).

    ## Episode End
    Terminated when the ball's centre is within ``target_radius`` of the target
    (checked after every substep, as RLPy does); truncated after ``max_steps``
    steps (default 1000).

    ## Arguments
    ``config`` (a :class:`PinballConfig`, a path to a table file, or None for
    ``pinball_simple_single``), ``noise`` in [0, 1], ``max_steps`` (positive
    int), ``goal_reward``, ``step_reward``, ``thrust_reward``,
    ``render_mode`` (None or "rgb_array").

    ## Version History
    - v0: this version (registered as ``hirl/Pinball-v0``).

    ## References
    - Konidaris, G. D., Barto, A. G. (2009). Skill discovery in continuous
      reinforcement learning domains using skill chaining. NIPS 22.
    - RLPy ``rlpy/Domains/Pinball.py`` (BSD 3-Clause), whose table file we ship.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, config=None, noise: float = NOISE, max_steps: int = MAX_STEPS,
                 goal_reward: float = 1.0, step_reward: float = 0.0, thrust_reward: float = 0.0,
                 render_mode=None):
        if config is None or isinstance(config, (str, os.PathLike)):
            config = read_config(config)
        if not isinstance(config, PinballConfig):
            raise TypeError(f"config must be a PinballConfig, a path or None, got {type(config).__name__}")
        self.noise = _check_unit("noise", noise)
        if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = config
        self.max_steps = int(max_steps)
        self.goal_reward = float(goal_reward)
        self.step_reward = float(step_reward)
        self.thrust_reward = float(thrust_reward)
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.observation_space = spaces.Box(
            low=np.array([0.0, 0.0, -MAX_VELOCITY, -MAX_VELOCITY]),
            high=np.array([1.0, 1.0, MAX_VELOCITY, MAX_VELOCITY]), dtype=np.float64)
        self.dt = config.ball_radius  # one step moves the ball by velocity * radius
        self._max_substep = MAX_SUBSTEP_RADII * config.ball_radius
        self.space = self._build_space()
        self._body = self._ball = None
        self._t = 0
        self._background = None

    def _build_space(self) -> pymunk.Space:
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.damping = 1.0  # drag is applied once per step, as in the original
        # pymunk's defaults are tuned for pixel units; the table is the unit square
        space.collision_slop = 1e-6
        for poly in self.config.polygons:
            for piece in triangulate(poly):
                shape = pymunk.Poly(space.static_body, [tuple(v) for v in piece])
                shape.elasticity = 1.0
                shape.friction = 0.0
                space.add(shape)
        return space

    def _place_ball(self, x, y, vx, vy, fresh: bool = False):
        # The ball leaves the space and re-enters it at (x, y, vx, vy): Chipmunk
        # drops every cached contact (arbiter) of a removed shape, so no
        # warm-started impulse survives and the step depends only on the state.
        # Reusing the body is bit-identical to a new one (tested) and cheaper;
        # ``fresh`` builds a new body (reset does, and the test compares the two).
        if self._body is not None:
            self.space.remove(self._body, self._ball)
        if fresh or self._body is None:
            body = pymunk.Body(1.0, float("inf"))
            ball = pymunk.Circle(body, self.config.ball_radius)
            ball.elasticity = 1.0
            ball.friction = 0.0
        else:
            body, ball = self._body, self._ball
            body.angular_velocity = 0.0
            body.angle = 0.0
            body.force = (0.0, 0.0)
        body.position = (x, y)
        body.velocity = (vx, vy)
        self.space.add(body, ball)
        self._body, self._ball = body, ball
        return ball

    def reset(self, *, seed=None, options=None):
        state = check_reset_options(type(self).__name__, options, allowed=("state",)).get("state")
        super().reset(seed=seed)
        if state is None:
            x, y = self.config.start
            vx = vy = 0.0
        else:
            s = np.asarray(state, dtype=np.float64)
            if s.shape != (4,) or not np.all(np.isfinite(s)):
                raise ValueError(f"options['state'] must be 4 finite numbers, got {state!r}")
            x, y, vx, vy = (float(v) for v in s)
            vx, vy = (min(max(v, -MAX_VELOCITY), MAX_VELOCITY) for v in (vx, vy))
        ball = self._place_ball(x, y, vx, vy, fresh=True)
        if state is not None and self.space.shape_query(ball):
            raise ValueError(f"options['state'] puts the ball at ({x}, {y}), overlapping the table's polygons")
        self._t = 0
        self._state = np.array([x, y, vx, vy])
        return self._state.copy(), {"collision": False}

    def _in_target(self, p) -> bool:
        return _in_target(self.config, p)

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}; use 0..4")
        if self._body is None:
            raise RuntimeError("call reset() before step()")
        a = int(action)
        if self.noise > 0 and self.np_random.random() < self.noise:
            a = int(self.np_random.integers(len(ACTIONS)))
        # A fresh body at the observed state every step: no contact cache (pymunk's
        # warm-started impulses) survives between steps, so the next state depends
        # on the observation and the action only. The system is then Markov in
        # (x, y, xdot, ydot), which the tabular model and PinballSimulator assume.
        self._place_ball(*self._state)
        self._state, reached, collision = _advance(self.space, self._body, self.config, self._state, a,
                                                   self.dt, self._max_substep)
        self._t += 1
        if reached:
            reward = self.goal_reward
        else:
            reward = self.step_reward if a == len(ACTIONS) - 1 else self.thrust_reward
        truncated = (not reached) and self._t >= self.max_steps
        return self._state.copy(), reward, reached, truncated, {"collision": bool(collision)}

    # --- pictures ---------------------------------------------------------------

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        size = 400
        if self._background is None:
            self._background = _table_image(self.config, size)
        img = self._background.copy()
        if self._body is not None:
            _disc(img, self._state[:2], self.config.ball_radius, (20, 20, 20))
        return img


def _pixel_grid(size: int):
    c = (np.arange(size) + 0.5) / size
    X, Y = np.meshgrid(c, c)  # row r <-> y = (r + 0.5) / size: y grows downwards, as RLPy drew it
    return X, Y


def _table_image(config: PinballConfig, size: int) -> np.ndarray:
    from matplotlib.path import Path

    X, Y = _pixel_grid(size)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    img = np.full((size, size, 3), 232, dtype=np.uint8)
    for k, poly in enumerate(config.polygons):
        mask = Path(poly).contains_points(pts, radius=1e-9).reshape(size, size)
        img[mask] = (64, 64, 64) if k < config.N_BORDERS else (40, 70, 160)
    _disc(img, config.target, config.target_radius, (220, 40, 40))
    return img


def _disc(img, centre, radius, colour):
    size = img.shape[0]
    X, Y = _pixel_grid(size)
    img[(X - centre[0]) ** 2 + (Y - centre[1]) ** 2 <= max(radius, 0.5 / size) ** 2] = colour


def draw_table(ax, config=None, *, y_down: bool = True, show_start: bool = True,
               obstacle_color="tab:blue", border_color="0.35", target_color="tab:red"):
    """Draw a table on a matplotlib Axes (equal aspect, unit square); returns ``ax``.

    ``y_down`` (default True) shows y growing downwards, as RLPy's viewer and
    Konidaris and Barto's figures do: start bottom left, target top right.
    Trajectories drawn afterwards with ``ax.plot(x, y)`` land in the same frame.
    """
    from matplotlib.patches import Circle, Polygon

    if config is None or isinstance(config, (str, os.PathLike)):
        config = read_config(config)
    for k, poly in enumerate(config.polygons):
        border = k < config.N_BORDERS
        ax.add_patch(Polygon(poly, closed=True, facecolor=border_color if border else obstacle_color,
                             edgecolor="none", zorder=1))
    ax.add_patch(Circle(tuple(config.target), config.target_radius, color=target_color, zorder=2))
    if show_start:
        ax.add_patch(Circle(tuple(config.start), config.ball_radius, facecolor="white",
                            edgecolor="black", zorder=3))
    ax.set_xlim(0, 1)
    ax.set_ylim((1, 0) if y_down else (0, 1))
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return ax


# --- the batch-domain protocol (hirl.discretize) ------------------------------

class PinballSimulator:
    """Stateless batched Pinball for model estimation and evaluation.

    Follows the batch-domain protocol of :mod:`hirl.discretize`: the physics, action
    noise, target test and step cap of :class:`PinballEnv`, on states (x, y, xdot,
    ydot) [table units, velocity units]. Each ball of a batch is stepped in turn in one
    pymunk space, placed as a fresh body exactly as the environment does every step, so
    the two integrate identically (:func:`_advance`).

    - :meth:`reset_batch`: the table's first start at rest (deterministic; ``rng``
      is not drawn from, like :meth:`PinballEnv.reset`);
    - :meth:`step_batch`: action noise as the environment's, drawn from ``rng``:
      ``u = rng.random(n)``, then one ``rng.integers(5)`` per ball with ``u < noise``
      in batch order; success = the centre entered the target; there is no failure
      state. With a batch of one and the env's generator the draws are the env's, so
      the simulator reproduces the env step for step.
    - :meth:`valid`: the ball does not overlap a polygon (and lies in the unit square).

    Cost: about as many pymunk steps as the environment (tens of thousands of
    simulator steps per second).
    """

    n_actions = len(ACTIONS)
    coordinate_names = ("x", "y", "xdot", "ydot")

    def __init__(self, config=None, noise: float = NOISE, max_steps: int = MAX_STEPS):
        env = PinballEnv(config=config, noise=noise, max_steps=max_steps)  # validates the arguments
        self.config, self.noise, self.max_steps = env.config, env.noise, env.max_steps
        self._env = env

    def __repr__(self):
        return f"PinballSimulator(noise={self.noise}, max_steps={self.max_steps})"

    def __getstate__(self):  # pymunk spaces do not pickle (joblib workers rebuild them)
        return {"config": self.config, "noise": self.noise, "max_steps": self.max_steps}

    def __setstate__(self, st):
        self.__init__(st["config"], st["noise"], st["max_steps"])

    @staticmethod
    def _check_states(states) -> np.ndarray:
        s = np.asarray(states, dtype=np.float64)
        if s.ndim != 2 or s.shape[1] != 4:
            raise ValueError(f"states must have shape (n, 4), got {s.shape}")
        if not np.all(np.isfinite(s)):
            raise ValueError("states must be finite")
        return s

    def reset_batch(self, n: int, rng=None) -> np.ndarray:
        """(n, 4) start states: the table's first start, at rest."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n must be a positive integer, got {n!r}")
        x, y = self.config.start
        return np.tile(np.array([x, y, 0.0, 0.0]), (int(n), 1))

    def step_batch(self, states, actions, rng):
        """One step of every ball: ``(next_states (n, 4), success (n,), failure (n,))``."""
        s = self._check_states(states)
        n = s.shape[0]
        a = np.asarray(actions)
        if a.shape != (n,) or a.dtype.kind not in "iu":
            raise ValueError(f"actions must be an integer array of shape ({n},), got {a.dtype} {a.shape}")
        if n and (a.min() < 0 or a.max() >= len(ACTIONS)):
            raise ValueError(f"actions must lie in 0..{len(ACTIONS) - 1}")
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy Generator, got {type(rng).__name__}")
        a = a.astype(np.int64).copy()
        if self.noise > 0 and n:
            flip = np.flatnonzero(rng.random(n) < self.noise)
            for i in flip:  # one draw per ball, in batch order (the env's order for n = 1)
                a[i] = rng.integers(len(ACTIONS))
        env = self._env
        nxt = np.empty_like(s)
        success = np.zeros(n, dtype=bool)
        self.last_collision = np.zeros(n, dtype=bool)
        for i in range(n):
            env._place_ball(*s[i])
            nxt[i], success[i], self.last_collision[i] = _advance(
                env.space, env._body, self.config, s[i], int(a[i]), env.dt, env._max_substep)
        return nxt, success, np.zeros(n, dtype=bool)

    @staticmethod
    def coordinates(states) -> np.ndarray:
        """(n, 4) what the discretizer sees: the state (x, y, xdot, ydot) itself."""
        return PinballSimulator._check_states(states).copy()

    @staticmethod
    def from_coordinates(X) -> np.ndarray:
        """States (n, 4) for points ``X`` (n, 4): position clipped to the unit square,
        each velocity component to [-2, 2]."""
        X = np.array(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != 4:
            raise ValueError(f"coordinates must have shape (n, 4), got {X.shape}")
        X[:, :2] = np.clip(X[:, :2], 0.0, 1.0)
        X[:, 2:] = np.clip(X[:, 2:], -MAX_VELOCITY, MAX_VELOCITY)
        return X

    def goal_distance(self, states) -> np.ndarray:
        """(n,) distance of the ball's centre to the target's centre [table units] (the
        paper's RL baseline pays minus its square)."""
        s = self._check_states(states)
        return np.hypot(s[:, 0] - self.config.target[0], s[:, 1] - self.config.target[1])

    def valid(self, states) -> np.ndarray:
        """(n,) bool: the ball (its disc) overlaps no polygon."""
        s = self._check_states(states)
        return polygon_distance(self.config, s[:, :2]) >= self.config.ball_radius


def polygon_distance(config: PinballConfig, pts) -> np.ndarray:
    """(n,) distance from each point (n, 2) to the nearest polygon of ``config`` (its nearest
    edge), 0 inside one. The ball's disc at ``p`` overlaps no polygon when this is at least
    ``ball_radius``; the demonstrator grids the table with it
    (:func:`hirl.domains.pinball.expert.free_space`)."""
    from matplotlib.path import Path

    pts = np.asarray(pts, dtype=np.float64)
    d = np.full(len(pts), np.inf)
    for poly in config.polygons:
        for (ax_, ay), (bx, by) in zip(poly, np.roll(poly, -1, axis=0)):
            ex, ey = bx - ax_, by - ay
            u = np.clip(((pts[:, 0] - ax_) * ex + (pts[:, 1] - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
            d = np.minimum(d, np.hypot(pts[:, 0] - ax_ - u * ex, pts[:, 1] - ay - u * ey))
        if len(pts):
            d[Path(poly).contains_points(pts)] = 0.0
    return d
