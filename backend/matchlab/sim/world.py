"""The physical world: a pymunk space holding the walled field, the goals, the ball and the robots.

Robots are differential-drive boxes (thesis Fig. A.8). Each physics step the drive turns the
two wheel speeds into the body's velocity within Appendix A's limits before pymunk resolves
contacts: the forward speed moves towards the wheels' mean and the sideways velocity (what
turning leaves behind) towards zero, together within the acceleration ellipse of Fig. A.10
(semi-axes 2.8 m/s² tangential, A.4.1, and 4.26 m/s² centripetal, A.4.2), so a robot turning
harder than that slides; the spin follows the wheels' difference over the track within the
wheels' own limit. Contacts
(robot pushes ball, robots collide, ball bounces off walls) are pymunk's. The ball rolls with a
constant plus a speed-proportional resistance.

The drive acts once per ``step_s`` (16 ms by default, FIRASim's ODE step); pymunk resolves
contacts in ``substeps`` sub-steps of it (4: a 4 m/s ball moves 1.6 cm in each, less than its
radius) against thick static wall polygons, so neither the ball nor a robot passes a wall.
"""

from __future__ import annotations

import array
import math

import numpy as np
import pymunk
import pymunk.batch as batch

from matchlab.robots.league import League
from matchlab.sim.errors import SimError
from matchlab.robots.motion.drive import pulses_to_speed
from matchlab.robots.state import WorldState

WALL = 0.1  # m, thickness of the static wall blocks
BALL_TYPE, ROBOT_TYPE, WALL_TYPE = 1, 2, 3
_FIELDS = batch.BodyFields.ANGLE | batch.BodyFields.POSITION | batch.BodyFields.VELOCITY | batch.BodyFields.ANGULAR_VELOCITY
_SET = batch.BodyFields.VELOCITY | batch.BodyFields.ANGULAR_VELOCITY


def _clamp(x: float, lim: float) -> float:
    return lim if x > lim else (-lim if x < -lim else x)


def wall_polygons(league: League) -> list[list[tuple[float, float]]]:
    """Convex polygons of the static walls: sides, goal lines beside the mouths, goal boxes, corners."""
    p = league.pitch
    L, W, g, d, c, T = p.half_length, p.half_width, p.goal_width / 2, p.goal_depth, league.corner, WALL

    def box(x0, y0, x1, y1):
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]

    polys = [box(-L - d - T, W, L + d + T, W + T), box(-L - d - T, -W - T, L + d + T, -W)]
    for s in (-1, 1):
        xs = sorted((s * L, s * (L + T)))
        polys += [box(xs[0], g, xs[1], W), box(xs[0], -W, xs[1], -g)]  # goal line beside the mouth
        xg = sorted((s * L, s * (L + d)))
        polys += [box(xg[0], g, xg[1], g + T), box(xg[0], -g - T, xg[1], -g)]  # goal side walls
        xb = sorted((s * (L + d), s * (L + d + T)))
        polys.append(box(xb[0], -g - T, xb[1], g + T))  # goal back
        if c > 0:
            for t in (-1, 1):
                polys.append([(s * L, t * W), (s * (L - c), t * W), (s * L, t * (W - c))])
    return polys


class World:
    """Ball and ``2 x n`` robots on ``league``'s field; step with :meth:`step`, read with :meth:`state`.

    Wheel speeds are set in m/s at the wheel rim (:meth:`set_wheels`); they stay until changed,
    as on FIRASim. Team 0 plays on the left (defends x < 0).
    """

    def __init__(self, league: League, *, step_s: float = 0.016, substeps: int = 4):
        if not 0.001 <= step_s <= 0.05:
            raise SimError(f"physics step must be 1-50 ms, not {step_s * 1000:g} ms")
        self.league = league
        self.step_s = float(step_s)
        self.substeps = max(1, int(substeps))  # contact sub-steps: a 4 m/s ball moves 1.6 cm in each
        self.n = league.robots_per_team
        self.steps = 0
        rb, bb = league.robot, league.ball
        self.space = pymunk.Space()
        self.space.iterations = 10
        self.space.collision_slop = 0.0005  # m; pymunk's default (0.1) assumes pixels, not metres
        for poly in wall_polygons(league):
            shape = pymunk.Poly(self.space.static_body, poly)
            shape.elasticity, shape.friction, shape.collision_type = league.wall_elasticity, league.wall_friction, WALL_TYPE
            self.space.add(shape)
        self.ball = pymunk.Body(bb.mass, pymunk.moment_for_circle(bb.mass, 0, bb.radius))
        ball_shape = pymunk.Circle(self.ball, bb.radius)
        ball_shape.elasticity, ball_shape.friction, ball_shape.collision_type = bb.elasticity, bb.friction, BALL_TYPE
        self.space.add(self.ball, ball_shape)
        self.robots: list[list[pymunk.Body]] = [[], []]
        for side in (0, 1):
            for _ in range(self.n):
                body = pymunk.Body(rb.mass, pymunk.moment_for_box(rb.mass, (rb.size, rb.size)))
                shape = pymunk.Poly.create_box(body, (rb.size, rb.size))
                shape.elasticity, shape.friction, shape.collision_type = rb.elasticity, rb.friction, ROBOT_TYPE
                self.space.add(body, shape)
                self.robots[side].append(body)
        self.wheels = np.zeros((2, self.n, 2))  # m/s, (left, right) wheel per robot
        self._wheel_list = self.wheels.reshape(-1, 2).tolist()
        self._max_p = rb.max_pulses
        self._speed_of_pulse = pulses_to_speed(np.arange(-rb.max_pulses, rb.max_pulses + 1), rb)
        self._buf = batch.Buffer()
        self._dv = rb.max_tangential_accel * self.step_s
        self._dw = rb.max_angular_accel * self.step_s
        self._dlat = rb.max_centripetal_accel * self.step_s
        self._decay = bb.decay(self.step_s)
        self._roll = bb.rolling_decel * self.step_s
        self.kickoff_positions()

    # --- placing ---------------------------------------------------------------------------------
    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        self.ball.position, self.ball.velocity, self.ball.angular_velocity = (x, y), (vx, vy), 0.0
        self.space.reindex_shapes_for_body(self.ball)

    def place_robot(self, side: int, k: int, x: float, y: float, theta: float) -> None:
        body = self.robots[side][k]
        body.position, body.angle = (x, y), theta
        body.velocity, body.angular_velocity = (0.0, 0.0), 0.0
        self.space.reindex_shapes_for_body(body)

    def place_team(self, side: int, poses) -> None:
        for k, (x, y, th) in enumerate(np.asarray(poses, dtype=float)):
            self.place_robot(side, k, float(x), float(y), float(th))

    def kickoff_positions(self) -> None:
        """Ball on the centre spot, robots in a line in their own half facing the other goal."""
        self.place_ball(0.0, 0.0)
        L = self.league.pitch.half_length
        for side in (0, 1):
            s = -1.0 if side == 0 else 1.0
            for k in range(self.n):
                y = (k - (self.n - 1) / 2) * 0.2
                self.place_robot(side, k, s * L * (0.2 + 0.6 * k / max(1, self.n - 1)), y,
                                 0.0 if side == 0 else math.pi)

    # --- commands --------------------------------------------------------------------------------
    def set_wheels(self, side: int, speeds) -> None:
        """Wheel rim speeds (n, 2) m/s (left, right), clipped to the robot's top speed."""
        v = np.asarray(speeds, dtype=float).reshape(self.n, 2)
        top = self.league.robot.max_speed
        self.wheels[side] = np.clip(np.nan_to_num(v), -top, top)
        self._wheel_list = self.wheels.reshape(-1, 2).tolist()

    def command(self, side: int, pulses) -> None:
        """Wheel commands (n, 2) int pulses (-255..255, the radio's unit) through the speed law (A.3)."""
        p = np.asarray(pulses, dtype=np.int64).reshape(self.n, 2)
        self.wheels[side] = self._speed_of_pulse[np.clip(p, -self._max_p, self._max_p) + self._max_p]
        self._wheel_list = self.wheels.reshape(-1, 2).tolist()

    def set_wheel(self, side: int, k: int, left: float, right: float) -> None:
        top = self.league.robot.max_speed
        self.wheels[side, k] = (_clamp(float(left), top), _clamp(float(right), top))
        self._wheel_list = self.wheels.reshape(-1, 2).tolist()

    # --- time ------------------------------------------------------------------------------------
    def _bodies(self) -> list[float]:
        """(angle, x, y, vx, vy, omega) of the ball and then every robot, as one flat list.

        pymunk's batch lists the space's bodies in the order they were added, the static body
        (walls) last; it is left out here and padded back on writes.
        """
        self._buf.clear()
        batch.get_space_bodies(self.space, _FIELDS, self._buf)
        return np.frombuffer(self._buf.float_buf(), dtype=np.float64)[: 6 * (1 + 2 * self.n)].tolist()

    def _drive_and_roll(self) -> None:
        """Set every body's velocity for the next step (one batch read, one batch write)."""
        b = self._bodies()
        track = self.league.robot.wheel_track
        dv, dw, dlat = self._dv, self._dw, self._dlat
        out = []
        vx, vy = b[3], b[4]
        speed = math.hypot(vx, vy) * self._decay
        f = 0.0 if speed <= self._roll else (speed - self._roll) / (speed / self._decay)
        out += (vx * f, vy * f, 0.0)
        i = 6
        for vl, vr in self._wheel_list:
            th, vx, vy, w = b[i], b[i + 3], b[i + 4], b[i + 5]
            w += _clamp((vr - vl) / track - w, dw)
            c, s = math.cos(th), math.sin(th)
            u = vx * c + vy * s
            lat = vy * c - vx * s
            # Fig. A.10 (after Lepetic et al. 2003): the wheels' grip is an ellipse with semi-axes
            # at the tangential and centripetal limits; a demand outside it is scaled back onto it
            du, dl = 0.5 * (vl + vr) - u, -lat
            e = math.sqrt((du / dv) ** 2 + (dl / dlat) ** 2)
            if e > 1.0:
                du, dl = du / e, dl / e
            u += du
            lat += dl
            out += (u * c - lat * s, u * s + lat * c, w)
            i += 6
        out += (0.0, 0.0, 0.0)  # the static body
        buf = batch.Buffer()
        buf.set_float_buf(array.array("d", out))
        batch.set_space_bodies(self.space, _SET, buf)

    def step(self, n: int = 1) -> None:
        sub = self.step_s / self.substeps
        for _ in range(n):
            self._drive_and_roll()
            for _ in range(self.substeps):
                self.space.step(sub)
            self.steps += 1

    @property
    def t(self) -> float:
        return self.steps * self.step_s

    # --- reading ---------------------------------------------------------------------------------
    def state(self) -> WorldState:
        b = np.array(self._bodies()).reshape(-1, 6)
        r = b[1:].reshape(2, self.n, 6)
        robots = r[..., [1, 2, 0]]
        robots[..., 2] = np.pi - np.mod(np.pi - robots[..., 2], 2 * np.pi)
        return WorldState(t=self.t, step=self.steps, ball=b[0, 1:3], ball_vel=b[0, 3:5], robots=robots,
                          robot_vel=r[..., 3:6])
