"""The pybullet simulator: lpbench's :class:`~lpbench_core.interfaces.Simulator` for the bundled robot.

Each instance owns two pybullet DIRECT clients, so several can run in one process: the physics world, and
a copy of the obstacles alone that the lasers cast their rays in (Bullet's ray walk then skips the
robot's links and the floor, which rays never hit anyway). Physics runs at a fixed
``physics_rate``; per physics step the moving obstacles advance, the diff-drive controller rate-limits the
command into wheel speed targets, the arm servos track their targets and wheel odometry integrates.

What the robot observes (see :class:`~lpbench_pybullet.params.SimulatorParams` for the noise settings):

- ``pose``: the true base pose plus a seeded, slowly wandering localisation error (as a particle filter
  would report it);
- ``velocity`` and ``odom_pose``: wheel odometry whose wheel radii are off by a seeded few per mille, so
  the odometry pose drifts from the truth;
- ``scans``: both lasers, with seeded range noise;
- ``arm_joints``: the measured joint angles.

A variant with ``people`` walks them by the social force model (:mod:`lpbench_core.social_force`), stepped
``people_rate`` times a second with the robot's true pose and velocity; the lasers see them as
cylinders (:mod:`~lpbench_pybullet.people_bodies`). Ground truth gives each person's state, the distance
from the footprint to the person's disc, and contact from where that distance is 0 until it opens to
:data:`~lpbench_core.people.CONTACT_RELEASE`.
"""

from __future__ import annotations

import math

import numpy as np

from lpbench_core.crowd import crowd_for
from lpbench_core.geometry import FloatArray, Pose2D, Twist, wrap_angle
from lpbench_core.maps import KnownMap
from lpbench_core.observation import GroundTruth, Observation
from lpbench_core.people import PeopleState, touching
from lpbench_core.robot import RobotModel, transform
from lpbench_core.social_force import Crowd, RobotState
from lpbench_core.worlds import WorldInstance

from .clearance import FootprintClearance, NearestObstacle
from .drive import DiffDriveController, WheelOdometry
from .engine import pb
from .lasers import LaserArray
from .noise import LocalisationError, NoiseStreams
from .params import SimulatorParams
from .people_bodies import PeopleBodies
from .robot_body import RobotBody, planar_pose
from .scene import Scene

GRAVITY = 9.81


class PybulletSimulator:
    """The robot in a world of primitives, simulated by pybullet. Call :meth:`load` before anything else."""

    def __init__(self, params: SimulatorParams) -> None:
        self.params = params
        self.dt = 1.0 / params.physics_rate
        self.client: int | None = None
        self.ray_client: int | None = None
        self._steps = 0
        self._cmd = Twist()

    # -- lifecycle -------------------------------------------------------------------------------------

    def load(self, world: WorldInstance, robot: RobotModel, start: Pose2D, seed: int) -> None:
        self.close()
        p = self.params
        self.client = pb.connect(pb.DIRECT)
        pb.setTimeStep(self.dt, physicsClientId=self.client)
        pb.setGravity(0.0, 0.0, -GRAVITY, physicsClientId=self.client)
        pb.setPhysicsEngineParameter(numSolverIterations=p.solver_iterations, physicsClientId=self.client)
        self.world = world
        self.robot = robot
        held = world.arm_trajectory is None
        self._held_ee_pose = robot.arm.forward(self._arm_target(0.0)) if held else None  # 4x4, in base_link
        self.scene = Scene(self.client, world.obstacles)
        self.ray_client = pb.connect(pb.DIRECT)
        self.ray_scene = Scene(self.ray_client, world.obstacles, floor=False)
        payload = robot.payload_mass if p.payload_mass is None else p.payload_mass
        self.body = RobotBody(self.client, robot, payload, p.arm_position_gain, p.arm_velocity_gain)
        self.controller = DiffDriveController(robot.limits, robot.wheel_radius, robot.wheel_separation)
        self._footprint = FootprintClearance(robot.footprint.vertices)
        self._nearest = NearestObstacle(self._footprint, self.scene.static_box_outlines)
        self._map: KnownMap | None = None
        self.start = self._seed_noise(seed, start)
        self._add_people(seed)
        self._cmd = Twist()
        self._steps = 0
        self.body.place(self.start, self._arm_target(0.0))
        self.body.command_arm(self._arm_target(0.0))
        self.body.drive_wheels(0.0, 0.0)
        self._settle()

    def _seed_noise(self, seed: int, start: Pose2D) -> Pose2D:
        """Set up odometry, localisation and lasers with their noise streams; returns the true start pose."""
        p = self.params
        noise = NoiseStreams.from_seed(seed)
        scale = 1.0 if p.noise else 0.0
        drift = scale * p.odom_drift_std * noise.odometry.standard_normal(2)
        self.odometry = WheelOdometry(
            self.robot.wheel_radius, self.robot.wheel_separation, 1.0 + drift[0], 1.0 + drift[1]
        )
        xy, yaw = scale * p.localisation_noise_xy, scale * p.localisation_noise_yaw
        self.localisation = LocalisationError((xy, xy, yaw), p.localisation_noise_tau, noise.localisation)
        scan_scale = scale if p.scan_noise else 0.0
        scan_std = tuple(
            scan_scale * (laser.noise_std if p.scan_noise_std is None else p.scan_noise_std)
            for laser in self.robot.lasers
        )
        self.lasers = LaserArray(self.ray_client, self.robot.lasers, scan_std, noise.scan, p.scan_threads)
        dx, dy, dyaw = (
            scale * np.array([p.start_noise_xy, p.start_noise_xy, p.start_noise_yaw]) * noise.start.standard_normal(3)
        )
        return Pose2D(start.x + float(dx), start.y + float(dy), float(wrap_angle(start.yaw + dyaw)))

    def _add_people(self, seed: int) -> None:
        """The variant's crowd, drawn from the trial ``seed`` clear of the robot's start, and its bodies in the
        lasers' world (none without people)."""
        self.crowd: Crowd | None = None
        self._touching: np.ndarray | None = None  # whom the footprint touched at the last ground truth
        if not self.world.people:
            return
        self._people_every = round(self.params.physics_rate / self.params.people_rate)
        reach = self.robot.footprint.circumscribed_radius
        self.crowd = crowd_for(self.world, seed, keep_clear=[(self.start.x, self.start.y, reach)])
        self.people_bodies = PeopleBodies(self.ray_client, self.crowd.radius, self.crowd.heights, self.crowd.positions)

    def _settle(self) -> None:
        """Let contacts and servos come to rest before the trial clock starts."""
        self.scene.move_obstacles(0.0)
        for _ in range(round(self.params.settle_time * self.params.physics_rate)):
            pb.stepSimulation(physicsClientId=self.client)

    def close(self) -> None:
        for client in (self.client, self.ray_client):
            if client is not None:
                pb.disconnect(physicsClientId=client)
        self.client = self.ray_client = None

    # -- simulator interface ---------------------------------------------------------------------------

    @property
    def time(self) -> float:
        return self._steps * self.dt

    def known_map(self) -> KnownMap:
        if self._map is None:
            self._map = KnownMap.from_obstacles(
                self.world.mapped_obstacles, self.world.world.bounds, self.params.map_resolution
            )
        return self._map

    def observe(self) -> Observation:
        rotation, origin = self.body.base_transform()
        self.ray_scene.move_obstacles(self.time)
        if self.crowd is not None:
            self.people_bodies.place(self.crowd.positions)
        return Observation(
            t=self.time,
            pose=self.localisation.apply(planar_pose(rotation, origin), self.time),
            velocity=self.odometry.twist,
            odom_pose=self.odometry.pose,
            scans=self.lasers.scan(rotation, origin),
            arm_joints=self.body.arm_joints(),
        )

    def apply(self, cmd: Twist) -> None:
        if not cmd.is_finite():
            raise ValueError(f"the velocity command must be finite, got {cmd}")
        self._cmd = cmd

    def step(self, duration: float) -> None:
        count = round(duration / self.dt)
        if count < 0 or not math.isclose(count * self.dt, duration, rel_tol=1e-9, abs_tol=1e-9):
            raise ValueError(f"step duration {duration} s is not a whole number of {self.dt:.6g} s physics steps")
        follow = self.world.arm_trajectory is not None
        for _ in range(count):
            t = (self._steps + 1) * self.dt
            self.scene.move_obstacles(t)
            if follow:
                self.body.command_arm(self._arm_target(t))
            self.body.drive_wheels(*self.controller.update(self._cmd, self.dt))
            pb.stepSimulation(physicsClientId=self.client)
            self._steps += 1
            self.odometry.update(*self.body.wheel_speeds(), self.dt)
            if self.crowd is not None and self._steps % self._people_every == 0:
                pose, _, twist = self.body.base_state()
                self.crowd.step(self._people_every * self.dt, RobotState.at(pose, twist, self.robot.footprint))

    def ground_truth(self) -> GroundTruth:
        pose, z, twist = self.body.base_state()
        t = self.time
        names = sorted({self.scene.name_of(b) for b in self.body.touching() if b != self.scene.floor} - {""})
        return GroundTruth(
            t=t,
            pose=pose,
            twist=twist,
            ee_actual=self.body.ee_position(),
            ee_expected=self._ee_expected(pose, z, t),
            clearance=0.0 if names else math.nan,  # measured after the trial: clearances()
            contact=",".join(names),
            people=None if self.crowd is None else self._people_state(pose),
        )

    def _people_state(self, pose: Pose2D) -> PeopleState:
        """Every person now, with the distance (m) from the footprint at ``pose`` to its disc, and contact
        (:func:`~lpbench_core.people.touching`: from 0 until the gap opens to a few centimetres)."""
        crowd = self.crowd
        assert crowd is not None
        distance = self._footprint.to_circles(pose, crowd.positions, crowd.radius)
        self._touching = touching(distance, self._touching)
        return PeopleState(crowd.ids, crowd.radius, crowd.positions, crowd.velocities, distance, self._touching)

    # -- extras ----------------------------------------------------------------------------------------

    def clearance(self, pose: Pose2D, t: float) -> float:
        """Distance (m) from the footprint at ``pose`` to the nearest obstacle at time ``t`` (inf if none)."""
        return float(self.clearances(np.array([t]), np.array([[pose.x, pose.y, pose.yaw]]))[0])

    def clearances(self, t: FloatArray, poses: FloatArray) -> FloatArray:
        """Distance (S,) m from the footprint at each base pose (S, 3: x, y, yaw in ``map``) to the nearest
        obstacle at its time ``t`` (S,) s, inf where there is none: the clearance the ground truth leaves
        to be measured after the trial, all samples at once."""
        t, poses = np.asarray(t, dtype=float), np.asarray(poses, dtype=float).reshape(-1, 3)
        return self._nearest.distances(poses, self.scene.moving_box_outlines_at(t), *self.scene.cylinder_circles_at(t))

    def _ee_expected(self, pose: Pose2D, base_z: float, t: float) -> FloatArray:
        """Where the arm's commanded joints at time ``t`` (s) put the end effector (m, ``map``) with ``base_link``
        at ``pose``, ``base_z`` (m) up: :meth:`~lpbench_core.robot.RobotModel.ee_in_map`, with the arm's
        forward kinematics computed once when the arm holds one pose throughout."""
        ee_pose = self._held_ee_pose if self._held_ee_pose is not None else self.robot.arm.forward(self._arm_target(t))
        return (transform((pose.x, pose.y, base_z), (0.0, 0.0, pose.yaw)) @ ee_pose)[:3, 3]

    def _arm_target(self, t: float) -> FloatArray:
        """The arm's commanded joints (rad) at time ``t`` (s)."""
        trajectory = self.world.arm_trajectory
        return np.asarray(self.robot.transport_pose, dtype=float) if trajectory is None else trajectory.at(t)

    def render(self, width: int = 640, height: int = 480) -> np.ndarray:
        """A top-down colour image (height, width, 3; uint8) of the whole world, by pybullet's TinyRenderer."""
        x0, y0, x1, y1 = self.world.world.bounds
        centre = [(x0 + x1) / 2.0, (y0 + y1) / 2.0, 0.0]
        fov = 40.0
        extent = max((y1 - y0) / 2.0, (x1 - x0) / 2.0 * height / width) * 1.05
        eye_height = extent / math.tan(math.radians(fov / 2.0))
        view = pb.computeViewMatrix([centre[0], centre[1], eye_height], centre, [0.0, 1.0, 0.0])
        projection = pb.computeProjectionMatrixFOV(fov, width / height, 0.1, eye_height + 5.0)
        image = pb.getCameraImage(
            width, height, view, projection, renderer=pb.ER_TINY_RENDERER, physicsClientId=self.client
        )[2]
        return np.asarray(image, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]
