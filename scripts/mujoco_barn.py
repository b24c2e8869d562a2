#!/usr/bin/env python3
"""BARN worlds in MuJoCo, driven by pathlab's planners over the control stream.

    scripts/mujoco_barn.py DIR --planners P[,Q] --runs N --seed S --out FILE
                           [--worlds 0,12] [--server HOST:PORT] [--token T]
                           [--pathlab BIN] [--timestep 0.001] [--robot jackal]
                           [--cone pyramidal] [--traction MU] [--footprint L,W]
                           [--explain] [--record FILE]

DIR holds BARN's worlds/world_N.world and path_files/path_N.npy. Each world is
read by pathlab itself (`pathlab import --preset barn`: the same cylinders and
walls its benchmark uses) and built in MuJoCo as static geoms beside a Jackal
made from jackal_description's figures with BARN's UST-10 (JACKAL below). Each
run opens a `pathlab.v1.Drive/Session` (robot --robot, BARN's robot by default;
BARN's rules: 1 m, 100 s), then, once a control period (the session's sim.dt),
sends the pose the profile's planner gets (the EKF's of the wheels and the IMU
for BARN's robot, Ekf below) and the scans of its LiDAR as the profile has it,
and applies the command through the
Jackal's velocity controller (jackal_control's limits and timeout, the
0.1 s of command and scan latency pathlab's Jackal profile has) to four
velocity-servoed wheels. A run ends at the first contact of any robot geom
(chassis or wheel) with an obstacle (BARN's collision_publisher counts any link
touching anything but the ground), when the true pose is within 1 m of the goal
(success), at the session's end, or 100 s after BARN's clock starts (when the
robot is sim.clock_start_distance from its start; its time counts from then). Each run
is one line of BARN's per-run format, `world success collision timeout time
score` (score on the 2 t_opt scale), which `pathlab benchmark barn DIR
--compare P=FILE` reads as it reads Gazebo's files.

Without --server it starts its own `pathlab serve` (in-memory store, no
workers) and stops it at the end. Dependencies: scripts/requirements-mujoco.txt.

The physics step (--timestep, 1 ms by default): open-loop command sequences
(the table is in docs/mujoco.md) move the robot within 2 cm and 5° of the 1 ms
motion after 5 s at 0.5 ms, and up to 40 cm and 42° off at 2 ms: 1 ms is
converged where 2 ms is not. Without the tyres' compliance (TYRE_*) the rigid
robot hopped on three wheels while turning and its turn rate never converged
(0.9 to 2.9 rad/s for 4 asked, from 4 to 0.1 ms, with the floor's friction
then at 1).
`dwa` runs 9.1x faster than real time (median of 250 runs) with pathlab's DWA
on the same two cores.
"""

import argparse
import json
import math
import os
import queue
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import mujoco

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# jackal_description/urdf/jackal.urdf.xacro (jackal/jackal) and
# jackal_control/config/control.yaml.
JACKAL = {
    "wheelbase": 0.262,
    "track": 0.37559,
    "wheel_radius": 0.098,
    "wheel_width": 0.040,
    "wheel_vertical_offset": 0.0345,
    "wheel_mass": 0.477,
    "wheel_inertia": (0.0013, 0.0024, 0.0013),
    "chassis": (0.420, 0.310, 0.184),
    "chassis_mass": 16.523,
    "chassis_com": (0.012, 0.002, 0.067),
    "chassis_inertia": (0.3136, 0.3922, 0.4485),
    # The wheels' Gazebo tags: mu1 = mu2 = 0.5. Gazebo (ODE) takes the
    # smaller of two surfaces' coefficients and its ground plane's are 100 and
    # 50, so the tyres grip at 0.5; MuJoCo takes the larger, so the floor gets
    # the tyres' own.
    "friction": 0.5,
    # The diff-drive controller's kinematics and limits.
    "wheel_separation_multiplier": 1.5,
    "max_speed": 2.0,
    "max_accel": 20.0,
    "max_turn_rate": 4.0,
    "max_turn_accel": 25.0,
    "cmd_vel_timeout": 0.25,
    # BARN's UST-10 (accessories/hokuyo_ust10.urdf.xacro): on the front mount
    # (mid mount + 0.12 m, on the chassis top at 0.184) plus BARN's
    # JACKAL_LASER_OFFSET "-0.065 0 0.01", its focal point 0.0474 above the
    # bracket's base; 1.1 kg with the macro's box inertia.
    "lidar_mount": (0.12 - 0.065, 0.0, 0.184 + 0.01 + 0.0474),
    "laser_mass": 1.1,
    "laser_inertia": (0.0833333 * 1.1 * (0.102 ** 2 + 0.152 ** 2),
                      0.0833333 * 1.1 * (0.105 ** 2 + 0.152 ** 2),
                      0.0833333 * 1.1 * (0.105 ** 2 + 0.102 ** 2)),
    # jackal.gazebo's hector IMU (50 Hz): headingGaussianNoise, headingDrift,
    # rateGaussianNoise, rateDrift; hector's drift frequency 1/3600 s.
    "imu": (0.005, 0.005, 0.005, 0.005),
}
# What collides, wheels included: from the front tyre's front to the rear's
# back, and from one wheel's outer face to the other's.
WHEELS_OUTLINE = (
    JACKAL["wheelbase"] + 2 * JACKAL["wheel_radius"],
    JACKAL["track"] + JACKAL["wheel_width"],
)
# The wheel axle height above the ground: base_link sits at the wheel radius
# minus the wheels' vertical offset.
BASE_HEIGHT = JACKAL["wheel_radius"] - JACKAL["wheel_vertical_offset"]
# A velocity servo stiff enough that a wheel follows its target within a few
# milliseconds (Gazebo's velocity joint interface sets the joint velocity with
# an unbounded motor): time constant ~ (wheel + a quarter of the body, reflected)
# / kv = (0.0024 + 16.5 * 0.098^2 / 4) / 20 ~ 2 ms.
WHEEL_KV = 20.0
OBSTACLE_HEIGHT = 1.0
# The tyres' radial compliance, as a spring and damper between the chassis and
# each wheel: a rigid body on four rigid wheels rests on three, and hops when
# its wheels scrub. 9 kN/m sinks a quarter of the robot's weight 5 mm; the
# damper makes that corner critically damped (2 sqrt(k m), m ~ 4.3 kg).
TYRE_STIFFNESS = 9000.0
TYRE_DAMPING = 2.0 * math.sqrt(9000.0 * 4.3)


def jackal_mjcf(world, timestep, cone="pyramidal"):
    """The MJCF of the Jackal at BARN's start in `world` (pathlab's world JSON)."""
    j = JACKAL
    lx, ly, lz = j["chassis"]
    sx, sy = world["start"]
    gx, gy = world["goal"]
    yaw = math.atan2(gy - sy, gx - sx)
    half = 0.5 * yaw
    obstacles = []
    for i, shape in enumerate(world["obstacles"] + world.get("walls", [])):
        if "radius" in shape:
            cx, cy = shape["center"]
            obstacles.append(
                f'<geom name="obstacle_{i}" type="cylinder" size="{shape["radius"]} {OBSTACLE_HEIGHT / 2}" '
                f'pos="{cx} {cy} {OBSTACLE_HEIGHT / 2}" class="obstacle"/>'
            )
        else:
            cx, cy = shape["center"]
            w, h = shape["size"]
            obstacles.append(
                f'<geom name="obstacle_{i}" type="box" size="{w / 2} {h / 2} {OBSTACLE_HEIGHT / 2}" '
                f'pos="{cx} {cy} {OBSTACLE_HEIGHT / 2}" euler="0 0 {shape.get("yaw", 0.0)}" class="obstacle"/>'
            )
    wheels = []
    for name, fx, fy in (
        ("front_left", 1, 1),
        ("front_right", 1, -1),
        ("rear_left", -1, 1),
        ("rear_right", -1, -1),
    ):
        x, y = fx * j["wheelbase"] / 2, fy * j["track"] / 2
        wheels.append(
            f"""
      <body name="{name}_wheel" pos="{x} {y} {j['wheel_vertical_offset']}">
        <joint name="{name}_tyre" type="slide" axis="0 0 1" stiffness="{TYRE_STIFFNESS}"
               damping="{TYRE_DAMPING}" range="-0.02 0.02" limited="true"/>
        <joint name="{name}_wheel_joint" type="hinge" axis="0 1 0" damping="0"/>
        <inertial pos="0 0 0" mass="{j['wheel_mass']}" diaginertia="{' '.join(map(str, j['wheel_inertia']))}"/>
        <geom name="{name}_wheel" type="cylinder" size="{j['wheel_radius']} {j['wheel_width'] / 2}"
              zaxis="0 1 0" class="robot"/>
        <geom name="{name}_tyre" type="sphere" size="{j['wheel_radius']}" class="tyre"/>
      </body>"""
        )
    actuators = "\n".join(
        f'<velocity name="{n}" joint="{n}_wheel_joint" kv="{WHEEL_KV}"/>'
        for n in ("front_left", "front_right", "rear_left", "rear_right")
    )
    mx, my, mz = j["lidar_mount"]
    return f"""
<mujoco model="jackal_barn">
  <option timestep="{timestep}" integrator="implicitfast" cone="{cone}"/>
  <default>
    <default class="robot">
      <geom contype="16" conaffinity="4" mass="0" group="2"/>
    </default>
    <default class="tyre">
      <geom contype="8" conaffinity="2" mass="0" friction="{j['friction']} 0.005 0.0001" condim="3"
            group="3" rgba="0 0 0 0"/>
    </default>
    <default class="obstacle">
      <geom contype="4" conaffinity="16" group="1" rgba="0.6 0.5 0.3 1"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="50 50 0.1" contype="2" conaffinity="2"
          friction="{j['friction']} 0.005 0.0001" group="0"/>
    {''.join(obstacles)}
    <body name="chassis" pos="{sx} {sy} {BASE_HEIGHT}" quat="{math.cos(half)} 0 0 {math.sin(half)}">
      <freejoint name="base"/>
      <inertial pos="{' '.join(map(str, j['chassis_com']))}" mass="{j['chassis_mass']}"
                diaginertia="{' '.join(map(str, j['chassis_inertia']))}"/>
      <geom name="chassis" type="box" size="{lx / 2} {ly / 2} {lz / 2}" pos="0 0 {lz / 2}" class="robot"/>
      <site name="lidar" pos="{mx} {my} {mz}"/>
      <body name="laser" pos="{mx} {my} {mz}">
        <inertial pos="0 0 0" mass="{j['laser_mass']}" diaginertia="{' '.join(map(str, j['laser_inertia']))}"/>
      </body>
      {''.join(wheels)}
    </body>
  </worldbody>
  <actuator>
    {actuators}
  </actuator>
</mujoco>
"""


class Jackal:
    """The Jackal in one BARN world: physics, its velocity controller, its LiDAR."""

    def __init__(self, world, timestep, scan, seed, cone="pyramidal"):
        self.model = mujoco.MjModel.from_xml_string(jackal_mjcf(world, timestep, cone))
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)
        m = self.model
        self.robot_geoms = {
            g for g in range(m.ngeom) if m.geom_contype[g] == 16
        }
        self.obstacle_geoms = {g for g in range(m.ngeom) if m.geom_contype[g] == 4}
        self.is_robot = np.array([g in self.robot_geoms for g in range(m.ngeom)])
        self.is_obstacle = np.array([g in self.obstacle_geoms for g in range(m.ngeom)])
        self.lidar = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "lidar")
        self.chassis = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "chassis")
        self.scan = scan
        n = len(scan["angles"])
        self.rays = np.zeros(n * 3)
        self.hit = np.zeros(n, dtype=np.int32)
        self.dist = np.zeros(n)
        self.rng = np.random.default_rng(seed)
        # Only obstacles reflect the beams (geom group 1).
        self.groups = np.array([0, 1, 0, 0, 0, 0], dtype=np.uint8)
        self.v = 0.0
        self.w = 0.0

    def pose(self):
        q = self.data.xquat[self.chassis]
        yaw = math.atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] ** 2 + q[3] ** 2))
        x, y = self.data.xpos[self.chassis][:2]
        return float(x), float(y), yaw

    def velocity(self):
        """Odometry's forward speed and yaw rate."""
        _, _, yaw = self.pose()
        lin = self.data.qvel[0:3]
        forward = lin[0] * math.cos(yaw) + lin[1] * math.sin(yaw)
        # A free joint's angular velocity is in the body frame.
        return float(forward), float(self.data.qvel[5])

    def ranges(self):
        """One scan of the session's LiDAR (BARN's: 720 beams over 270°) from
        the laser's mount, Gaussian noise."""
        m, d = self.model, self.data
        origin = d.site_xpos[self.lidar].copy()
        _, _, yaw = self.pose()
        a = yaw + self.scan["angles"]
        self.rays[0::3] = np.cos(a)
        self.rays[1::3] = np.sin(a)
        self.rays[2::3] = 0.0
        mujoco.mj_multiRay(
            m, d, origin, self.rays, self.groups, 1, -1, self.hit, self.dist, None,
            len(a), self.scan["range_max"],
        )
        r = self.dist + self.rng.normal(0.0, self.scan["noise"], len(a))
        r[(self.hit < 0) | (self.dist < 0) | (self.dist > self.scan["range_max"])] = math.inf
        return r

    def collided(self):
        """Whether any robot geom touches an obstacle now."""
        n = self.data.ncon
        if n == 0:
            return False
        a = self.data.contact.geom1[:n]
        b = self.data.contact.geom2[:n]
        return bool(np.any((self.is_robot[a] & self.is_obstacle[b]) | (self.is_robot[b] & self.is_obstacle[a])))

    def contact(self):
        """The first robot-obstacle contact now: (robot geom's name, obstacle
        geom's name), or None."""
        m, d = self.model, self.data
        for i in range(d.ncon):
            g = (d.contact.geom1[i], d.contact.geom2[i])
            for r, o in (g, g[::-1]):
                if self.is_robot[r] and self.is_obstacle[o]:
                    name = lambda k: mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, k)
                    return name(r), name(o)
        return None

    def explain(self, asked):
        """One line on the robot at a collision: what touched what, where, its
        motion (forward, sideways, yaw rate) and the command it had."""
        x, y, yaw = self.pose()
        lin = self.data.qvel[0:3]
        forward = lin[0] * math.cos(yaw) + lin[1] * math.sin(yaw)
        sideways = -lin[0] * math.sin(yaw) + lin[1] * math.cos(yaw)
        robot, obstacle = self.contact() or ("?", "?")
        return (f"{robot} touched {obstacle} at ({x:.2f}, {y:.2f}, {yaw:.2f}); "
                f"moving {forward:.2f} m/s ahead, {sideways:.2f} m/s sideways, "
                f"{self.data.qvel[5]:.2f} rad/s; controller at ({self.v:.2f}, {self.w:.2f}), "
                f"asked ({asked[0]:.2f}, {asked[1]:.2f})")

    def drive(self, v_cmd, w_cmd, period):
        """jackal_diff_drive_controller over one control period: speed and
        acceleration limits, then the wheels' velocity targets (the wheel
        separation times its multiplier), physics stepped through it. Returns
        whether the robot touched an obstacle."""
        j = JACKAL
        dv = max(-j["max_accel"] * period, min(j["max_accel"] * period, v_cmd - self.v))
        dw = max(-j["max_turn_accel"] * period, min(j["max_turn_accel"] * period, w_cmd - self.w))
        self.v = max(-j["max_speed"], min(j["max_speed"], self.v + dv))
        self.w = max(-j["max_turn_rate"], min(j["max_turn_rate"], self.w + dw))
        half = 0.5 * j["track"] * j["wheel_separation_multiplier"]
        left = (self.v - self.w * half) / j["wheel_radius"]
        right = (self.v + self.w * half) / j["wheel_radius"]
        self.data.ctrl[:] = [left, right, left, right]
        steps = max(1, round(period / self.model.opt.timestep))
        for _ in range(steps):
            mujoco.mj_step(self.model, self.data)
            if self.collided():
                return True
        return False

class Ekf:
    """jackal_control's robot_localization EKF in the plane, as pathlab's
    core/src/sim/ekf.rs has it: state (x, y, yaw, vx, vy, yaw rate),
    omnidirectional constant velocity, process noise robot_localization.yaml's
    (0.1, 0.1, 90°, 1, 1, 90° per second), first covariance 1e-9; fused once a
    control period from the wheel odometry (vx, vy = 0, yaw rate: the
    controller's as the wheels turn; control.yaml's 0.001, 0.001, 0.03) and the
    hector IMU (yaw and yaw rate of the truth, with drift and noise, their
    noise's variances)."""

    Q = np.array([0.1, 0.1, math.pi / 2, 1.0, 1.0, math.pi / 2])
    WHEELS = np.array([0.001, 0.001, 0.03])
    DRIFT_FREQUENCY = 1.0 / 3600.0

    def __init__(self, x, y, yaw, rng):
        self.x = np.array([x, y, yaw, 0.0, 0.0, 0.0])
        self.p = np.eye(6) * 1e-9
        self.drift = [0.0, 0.0]
        self.rng = rng

    def update(self, dt, wheels, yaw, rate):
        yaw_noise, yaw_drift, rate_noise, rate_drift = JACKAL["imu"]
        drive = math.sqrt(2 * self.DRIFT_FREQUENCY)
        z = self.rng.normal(0.0, 1.0, 4)
        self.drift[0] -= dt * (self.drift[0] * self.DRIFT_FREQUENCY + z[0] * drive * yaw_drift)
        self.drift[1] -= dt * (self.drift[1] * self.DRIFT_FREQUENCY + z[1] * drive * rate_drift)
        imu_yaw = wrap(yaw + self.drift[0] + z[2] * yaw_noise)
        imu_rate = rate + self.drift[1] + z[3] * rate_noise
        s, c = math.sin(self.x[2]), math.cos(self.x[2])
        vx, vy = self.x[3], self.x[4]
        self.x[0] += (vx * c - vy * s) * dt
        self.x[1] += (vx * s + vy * c) * dt
        self.x[2] = wrap(self.x[2] + self.x[5] * dt)
        f = np.eye(6)
        f[0, 2], f[0, 3], f[0, 4] = (-vx * s - vy * c) * dt, c * dt, -s * dt
        f[1, 2], f[1, 3], f[1, 4] = (vx * c - vy * s) * dt, s * dt, c * dt
        f[2, 5] = dt
        self.p = f @ self.p @ f.T + np.diag(self.Q * dt)
        for i, zi, r in ((3, wheels[0], self.WHEELS[0]), (4, 0.0, self.WHEELS[1]), (5, wheels[1], self.WHEELS[2]),
                         (2, imu_yaw, max(yaw_noise ** 2, 1e-12)), (5, imu_rate, max(rate_noise ** 2, 1e-12))):
            innovation = zi - self.x[i]
            if i == 2:
                innovation = wrap(innovation)
            k = self.p[:, i] / (self.p[i, i] + r)
            self.x += k * innovation
            self.x[2] = wrap(self.x[2])
            self.p -= np.outer(k, self.p[i, :])
            self.p = 0.5 * (self.p + self.p.T)

    def pose(self):
        return float(self.x[0]), float(self.x[1]), float(self.x[2])

    def velocity(self):
        return float(self.x[3]), float(self.x[5])


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def stubs():
    """pathlab's gRPC messages and stubs, compiled from proto/ into a temp dir."""
    from grpc_tools import protoc

    out = tempfile.mkdtemp(prefix="pathlab-stubs-")
    proto = os.path.join(REPO, "proto")
    code = protoc.main(
        [
            "protoc",
            f"-I{proto}",
            f"-I{os.path.join(os.path.dirname(protoc.__file__), '_proto')}",
            f"--python_out={out}",
            f"--grpc_python_out={out}",
            os.path.join(proto, "pathlab/v1/pathlab.proto"),
        ]
    )
    if code != 0:
        sys.exit("protoc failed on proto/pathlab/v1/pathlab.proto")
    sys.path.insert(0, out)
    from pathlab.v1 import pathlab_pb2, pathlab_pb2_grpc

    return pathlab_pb2, pathlab_pb2_grpc, out


def pathlab_binary(given):
    for candidate in (given, os.path.join(REPO, "target/release/pathlab"), shutil.which("pathlab")):
        if candidate and os.path.exists(candidate):
            return candidate
    sys.exit("no pathlab binary: build it (cargo build --release) or pass --pathlab BIN")


def start_server(binary):
    """`pathlab serve` on free loopback ports; its gRPC address."""
    p = subprocess.Popen(
        [binary, "serve", "--http", "127.0.0.1:0", "--grpc", "127.0.0.1:0", "--db",
         "sqlite::memory:", "--workers", "0", "--log-format", "json"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )
    for line in p.stderr:
        try:
            fields = json.loads(line).get("fields", {})
        except json.JSONDecodeError:
            continue
        if fields.get("message") == "listening":
            return p, fields["grpc"]
    sys.exit("pathlab serve exited before listening")


def barn_world(binary, directory, n):
    """World N as pathlab imports it, and its t_opt (reference path / 2 m/s)."""
    out = subprocess.run(
        [binary, "import", os.path.join(directory, "worlds", f"world_{n}.world"), "--preset", "barn"],
        check=True, capture_output=True, text=True,
    )
    world = json.loads(out.stdout)
    cells = np.load(os.path.join(directory, "path_files", f"path_{n}.npy"))
    points = [world["start"]] + [
        [x * 0.15 - 0.075 - 30 * 0.15, y * 0.15 + 0.075 + 5] for x, y in cells
    ] + [world["goal"]]
    length = sum(math.dist(a, b) for a, b in zip(points, points[1:]))
    return world, length / 2.0


def score(success, t, t_opt):
    return (t_opt / min(max(t, 2 * t_opt), 8 * t_opt)) if success else 0.0


def run(pb, rpc_stub, world, planner, seed, index, timestep, token, applied=None, overrides=None,
        explain=False, robot="jackal", cone="pyramidal"):
    """One run; (success, collision, timeout, time, wall seconds). `applied`,
    if a dict, gets the control period ("dt") and the command the wheels'
    controller was given each period ("commands"). `overrides`: SimParams
    fields the session gets beyond BARN's rules. With `explain`, a collision is
    described on stderr, and so is every run that does not succeed (how it
    ended, where the planner believed the robot was and where it was) or that
    backed up (the recoveries' escape at escape_vel: how far, how long). The
    robot's pose as the planner gets it is the EKF's when the session's
    profile says so (sim.pose_estimate "ekf"), the truth
    otherwise; the run is judged on the truth, timed by BARN's clock (from when
    the robot is sim.clock_start_distance from its start) and ends 100 s after
    it starts."""
    point = lambda p: pb.Point(x=p[0], y=p[1])
    requests = queue.Queue()
    robot_enum = {"jackal": pb.ROBOT_JACKAL, "jackal_kinematic": pb.ROBOT_JACKAL_KINEMATIC}[robot]
    requests.put(pb.DriveRequest(open=pb.DriveOpen(
        robot=robot_enum, planner=planner, goal=point(world["goal"]), goal_tolerance=1.0,
        bounds=pb.Bounds(min=point(world["bounds"]["min"]), max=point(world["bounds"]["max"])),
        params=pb.Params(sim=pb.SimParams(time_limit=100.0, **(overrides or {}))),
        seed=seed, run_world=world["name"], run_index=index,
    )))
    metadata = [("authorization", f"Bearer {token}")] if token else None
    answers = rpc_stub.Session(iter(requests.get, None), metadata=metadata)
    opened = next(answers).opened
    read = 1  # answers read, which every observation says (answered)
    sim = opened.params.sim
    period = sim.dt
    if applied is not None:
        applied["dt"] = period
    fov = math.radians(sim.lidar_fov_deg)
    n = int(sim.beams)
    step = fov / (n - 1)
    scan = {"angles": -fov / 2 + step * np.arange(n), "range_max": sim.range_max,
            "noise": sim.range_noise_sd}
    jackal = Jackal(world, timestep, scan, seed * 1_000_003 + index, cone)
    # The sensor where the session's profile puts it (BARN's: 0.055 m ahead).
    jackal.model.site_pos[jackal.lidar][0] = sim.lidar_offset
    mx, my = sim.lidar_offset, 0.0
    ekf = None
    if sim.pose_estimate == "ekf":
        ekf = Ekf(*jackal.pose(), np.random.default_rng(seed * 1_000_003 + index + 7_919))
    start = jackal.pose()[:2]
    clock_start = None
    scan_every = max(1, round(1.0 / (sim.scan_rate_hz * period)))
    scan_delay = round(sim.scan_latency / period)
    command_delay = round(sim.command_latency / period)
    in_flight, commands = [], []
    current, last_given = (0.0, 0.0), None
    k, wall = 0, time.perf_counter()
    outcome = None
    timed = lambda t: t - (clock_start or 0.0)
    backed, backing = 0.0, 0  # metres driven backwards under a backward command, periods
    ended = "the clock"
    try:
        while True:
            t = k * period
            truth = jackal.pose()
            if clock_start is None and math.dist(truth[:2], start) >= sim.clock_start_distance:
                clock_start = t
            # BARN's referee: success when the true pose is within 1 m of the goal.
            if math.dist(truth[:2], world["goal"]) <= 1.0:
                outcome = (True, False, False, timed(t))
                break
            x, y, yaw = ekf.pose() if ekf else truth
            if k % scan_every == 0:
                in_flight.append((k + scan_delay, jackal.ranges(), (x, y, yaw)))
            arrived = [s for s in in_flight if s[0] <= k]
            in_flight = [s for s in in_flight if s[0] > k]
            v, w = ekf.velocity() if ekf else jackal.velocity()
            scans = [pb.LaserScan(
                angle_min=-fov / 2, angle_increment=step, range_min=sim.range_min,
                range_max=sim.range_max, ranges=r.tolist(), sensor=pb.Pose2D(x=mx, y=my),
                taken_at=pb.Pose2D(x=at[0], y=at[1], theta=at[2])) for _, r, at in arrived]
            requests.put(pb.DriveRequest(observation=pb.Observation(
                t=t, pose=pb.Pose2D(x=x, y=y, theta=yaw),
                velocity=pb.Twist2D(linear=v, angular=w), scans=scans), answered=read))
            c = next(answers).command
            read += 1
            if c.state in (pb.DRIVE_STATE_ARRIVED, pb.DRIVE_STATE_FAILED):
                # Stopped short of the goal (where the planner believed it was,
                # or given up): BARN's referee would wait out the clock.
                outcome = (False, False, True, timed(t))
                ended = ("the planner's arrival" if c.state == pb.DRIVE_STATE_ARRIVED
                         else "the planner giving up")
                break
            if c.again:
                continue
            if not c.hold:
                commands.append((k + command_delay, c.velocity.linear, c.velocity.angular))
            while commands and commands[0][0] <= k:
                _, cv, cw = commands.pop(0)
                current, last_given = (cv, cw), k
            if last_given is not None and (k - last_given) * period > JACKAL["cmd_vel_timeout"] + 1e-9:
                current = (0.0, 0.0)
            if applied is not None:
                applied.setdefault("commands", []).append(list(current))
            before = jackal.pose() if current[0] < 0.0 else None
            if jackal.drive(current[0], current[1], period):
                outcome = (False, True, False, timed(t + period))
                if explain:
                    print(f"{planner} {world['name']} run {index} at {t + period:.2f} s: "
                          f"{jackal.explain(current)}", file=sys.stderr)
                break
            if before is not None:
                after = jackal.pose()
                backed -= ((after[0] - before[0]) * math.cos(before[2])
                           + (after[1] - before[1]) * math.sin(before[2]))
                backing += 1
            if ekf:
                ekf.update(period, (jackal.v, jackal.w), jackal.pose()[2], float(jackal.data.qvel[5]))
            k += 1
            if timed(k * period) > 100.0 + 1e-9:
                outcome = (False, False, True, timed(k * period))
                break
    finally:
        requests.put(None)
        answers.cancel()
    if explain and (not (outcome[0] or outcome[1]) or backing):
        truth = jackal.pose()
        believed = ekf.pose() if ekf else truth
        how = "succeeded" if outcome[0] else "collided" if outcome[1] else f"timed out by {ended}"
        print(f"{planner} {world['name']} run {index}: {how} at {outcome[3]:.2f} s, "
              f"believed at ({believed[0]:.2f}, {believed[1]:.2f}), truly at ({truth[0]:.2f}, "
              f"{truth[1]:.2f}), {math.dist(truth[:2], world['goal']):.2f} m from the goal, "
              f"pose error {math.dist(truth[:2], believed[:2]):.2f} m; backed up {backed:.2f} m "
              f"over {backing * period:.2f} s", file=sys.stderr)
    return (*outcome, time.perf_counter() - wall)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--planners", required=True)
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", required=True)
    ap.add_argument("--worlds", help="comma-separated world numbers (default: every world in DIR)")
    ap.add_argument("--server", help="host:port of a running pathlab gRPC server")
    ap.add_argument("--token", default=os.environ.get("PATHLAB_TOKEN"))
    ap.add_argument("--pathlab", help="the pathlab binary (default: target/release/pathlab, then PATH)")
    ap.add_argument("--timestep", type=float, default=0.001, help="MuJoCo's step (s)")
    ap.add_argument("--robot", choices=("jackal", "jackal_kinematic"), default="jackal",
                    help="the session's profile: BARN's robot (its sensor, outline, grip and EKF "
                    "pose), or the kinematic Jackal pathlab ran before (its sensor, the true pose)")
    ap.add_argument("--cone", choices=("pyramidal", "elliptic"), default="pyramidal",
                    help="MuJoCo's friction cone (docs/mujoco.md: pyramidal is the nearer to ODE)")
    ap.add_argument("--traction", type=float,
                    help="tell the planner another grip than the profile's (sim.traction)")
    ap.add_argument("--footprint", type=lambda t: tuple(float(v) for v in t.split(",")),
                    help="L,W: tell the planner another rectangle than the profile's "
                    "(sim.footprint_length, footprint_width); the chassis with its wheels spans "
                    "%.3f,%.3f (BARN's profile's), the chassis 0.42,0.33" % WHEELS_OUTLINE)
    ap.add_argument("--explain", action="store_true",
                    help="describe each collision on stderr: the geoms, the pose, the motion")
    ap.add_argument("--record", help="write the first run's commands (as the wheels' controller got "
                    "them, one a control period) to this JSON file, for scripts/open_loop.py")
    a = ap.parse_args()
    import grpc

    pb, rpc, stub_dir = stubs()
    binary = pathlab_binary(a.pathlab)
    server = None
    address = a.server
    if address is None:
        server, address = start_server(binary)
    if a.worlds:
        numbers = [int(n) for n in a.worlds.split(",")]
    else:
        numbers = sorted(int(f[6:-6]) for f in os.listdir(os.path.join(a.dir, "worlds"))
                         if f.startswith("world_") and f.endswith(".world"))
    planners = a.planners.split(",")
    overrides = {}
    if a.traction is not None:
        overrides["traction"] = a.traction
    if a.footprint is not None:
        overrides["footprint_length"], overrides["footprint_width"] = a.footprint
    outputs = {p: [] for p in planners}
    recorded = False
    try:
        stub = rpc.DriveStub(grpc.insecure_channel(address))
        for n in numbers:
            world, t_opt = barn_world(binary, a.dir, n)
            for planner in planners:
                for i in range(a.runs):
                    applied = {} if a.record and not recorded else None
                    success, collision, timeout, t, wall = run(pb, stub, world, planner, a.seed, i,
                                                                a.timestep, a.token, applied, overrides,
                                                                a.explain, a.robot, a.cone)
                    if applied is not None:
                        with open(a.record, "w") as f:
                            json.dump({"world": world["name"], "planner": planner, **applied}, f)
                        recorded = True
                    line = (f"{n} {int(success)} {int(collision)} {int(timeout)} {t:.4f} "
                            f"{score(success, t, t_opt):.4f}")
                    outputs[planner].append(line)
                    print(f"{planner} {line} ({wall:.1f} s wall, {t / wall:.1f}x real time)",
                          file=sys.stderr)
    finally:
        if server is not None:
            server.terminate()
            server.wait()
        shutil.rmtree(stub_dir, ignore_errors=True)
    for planner in planners:
        path = a.out if len(planners) == 1 else f"{os.path.splitext(a.out)[0]}_{planner}{os.path.splitext(a.out)[1]}"
        with open(path, "w") as f:
            f.write("\n".join(outputs[planner]) + "\n")
        print(f"wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
