from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class ExperimentStatus(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    EXPERIMENT_STATUS_UNSPECIFIED: _ClassVar[ExperimentStatus]
    EXPERIMENT_STATUS_QUEUED: _ClassVar[ExperimentStatus]
    EXPERIMENT_STATUS_RUNNING: _ClassVar[ExperimentStatus]
    EXPERIMENT_STATUS_DONE: _ClassVar[ExperimentStatus]
    EXPERIMENT_STATUS_FAILED: _ClassVar[ExperimentStatus]
    EXPERIMENT_STATUS_CANCELLED: _ClassVar[ExperimentStatus]

class Outcome(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    OUTCOME_UNSPECIFIED: _ClassVar[Outcome]
    OUTCOME_REACHED: _ClassVar[Outcome]
    OUTCOME_COLLISION: _ClassVar[Outcome]
    OUTCOME_TIMEOUT: _ClassVar[Outcome]
    OUTCOME_STUCK: _ClassVar[Outcome]
    OUTCOME_NO_PATH: _ClassVar[Outcome]
    OUTCOME_MISSED: _ClassVar[Outcome]

class MetricSet(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    METRIC_SET_UNSPECIFIED: _ClassVar[MetricSet]
    METRIC_SET_PAPER: _ClassVar[MetricSet]
    METRIC_SET_EXACT: _ClassVar[MetricSet]

class Metric(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    METRIC_UNSPECIFIED: _ClassVar[Metric]
    METRIC_LENGTH: _ClassVar[Metric]
    METRIC_SMOOTHNESS: _ClassVar[Metric]
    METRIC_SAFETY: _ClassVar[Metric]
    METRIC_CLEARANCE: _ClassVar[Metric]

class Robot(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    ROBOT_UNSPECIFIED: _ClassVar[Robot]
    ROBOT_BURGER: _ClassVar[Robot]
    ROBOT_JACKAL: _ClassVar[Robot]
    ROBOT_JACKAL_KINEMATIC: _ClassVar[Robot]

class UnknownCells(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    UNKNOWN_CELLS_UNSPECIFIED: _ClassVar[UnknownCells]
    UNKNOWN_CELLS_FREE: _ClassVar[UnknownCells]
    UNKNOWN_CELLS_BLOCKED: _ClassVar[UnknownCells]

class DriveState(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    DRIVE_STATE_UNSPECIFIED: _ClassVar[DriveState]
    DRIVE_STATE_DRIVING: _ClassVar[DriveState]
    DRIVE_STATE_RECOVERING: _ClassVar[DriveState]
    DRIVE_STATE_ARRIVED: _ClassVar[DriveState]
    DRIVE_STATE_FAILED: _ClassVar[DriveState]

class DriveFailure(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    DRIVE_FAILURE_UNSPECIFIED: _ClassVar[DriveFailure]
    DRIVE_FAILURE_NO_PATH: _ClassVar[DriveFailure]
    DRIVE_FAILURE_STUCK: _ClassVar[DriveFailure]
    DRIVE_FAILURE_TIMEOUT: _ClassVar[DriveFailure]
EXPERIMENT_STATUS_UNSPECIFIED: ExperimentStatus
EXPERIMENT_STATUS_QUEUED: ExperimentStatus
EXPERIMENT_STATUS_RUNNING: ExperimentStatus
EXPERIMENT_STATUS_DONE: ExperimentStatus
EXPERIMENT_STATUS_FAILED: ExperimentStatus
EXPERIMENT_STATUS_CANCELLED: ExperimentStatus
OUTCOME_UNSPECIFIED: Outcome
OUTCOME_REACHED: Outcome
OUTCOME_COLLISION: Outcome
OUTCOME_TIMEOUT: Outcome
OUTCOME_STUCK: Outcome
OUTCOME_NO_PATH: Outcome
OUTCOME_MISSED: Outcome
METRIC_SET_UNSPECIFIED: MetricSet
METRIC_SET_PAPER: MetricSet
METRIC_SET_EXACT: MetricSet
METRIC_UNSPECIFIED: Metric
METRIC_LENGTH: Metric
METRIC_SMOOTHNESS: Metric
METRIC_SAFETY: Metric
METRIC_CLEARANCE: Metric
ROBOT_UNSPECIFIED: Robot
ROBOT_BURGER: Robot
ROBOT_JACKAL: Robot
ROBOT_JACKAL_KINEMATIC: Robot
UNKNOWN_CELLS_UNSPECIFIED: UnknownCells
UNKNOWN_CELLS_FREE: UnknownCells
UNKNOWN_CELLS_BLOCKED: UnknownCells
DRIVE_STATE_UNSPECIFIED: DriveState
DRIVE_STATE_DRIVING: DriveState
DRIVE_STATE_RECOVERING: DriveState
DRIVE_STATE_ARRIVED: DriveState
DRIVE_STATE_FAILED: DriveState
DRIVE_FAILURE_UNSPECIFIED: DriveFailure
DRIVE_FAILURE_NO_PATH: DriveFailure
DRIVE_FAILURE_STUCK: DriveFailure
DRIVE_FAILURE_TIMEOUT: DriveFailure

class SimParams(_message.Message):
    __slots__ = ("dt", "scan_rate_hz", "beams", "range_min", "range_max", "range_noise_sd", "map_resolution", "log_odds_hit", "log_odds_miss", "log_odds_occupied", "log_odds_clamp", "footprint", "safety_margin", "max_speed", "max_turn_rate", "max_accel", "max_turn_accel", "goal_tolerance", "waypoint_tolerance", "turn_in_place", "heading_gain", "slow_radius", "time_limit", "stuck_time", "max_decisions", "lidar_fov_deg", "odometry_translation_noise", "odometry_heading_noise", "odometry_turn_noise", "footprint_length", "footprint_width", "command_latency", "command_timeout", "velocity_lag", "scan_latency", "body_margin", "turn_slip", "wheel_noise", "lidar_offset", "traction", "mass", "yaw_inertia", "wheelbase", "track", "wheel_separation_multiplier", "creep_speed", "com_offset", "friction", "pose_estimate", "imu_yaw_noise", "imu_yaw_drift", "imu_rate_noise", "imu_rate_drift", "clock_start_distance", "arrival_tolerance", "costmap_footprint_length", "costmap_footprint_width")
    DT_FIELD_NUMBER: _ClassVar[int]
    SCAN_RATE_HZ_FIELD_NUMBER: _ClassVar[int]
    BEAMS_FIELD_NUMBER: _ClassVar[int]
    RANGE_MIN_FIELD_NUMBER: _ClassVar[int]
    RANGE_MAX_FIELD_NUMBER: _ClassVar[int]
    RANGE_NOISE_SD_FIELD_NUMBER: _ClassVar[int]
    MAP_RESOLUTION_FIELD_NUMBER: _ClassVar[int]
    LOG_ODDS_HIT_FIELD_NUMBER: _ClassVar[int]
    LOG_ODDS_MISS_FIELD_NUMBER: _ClassVar[int]
    LOG_ODDS_OCCUPIED_FIELD_NUMBER: _ClassVar[int]
    LOG_ODDS_CLAMP_FIELD_NUMBER: _ClassVar[int]
    FOOTPRINT_FIELD_NUMBER: _ClassVar[int]
    SAFETY_MARGIN_FIELD_NUMBER: _ClassVar[int]
    MAX_SPEED_FIELD_NUMBER: _ClassVar[int]
    MAX_TURN_RATE_FIELD_NUMBER: _ClassVar[int]
    MAX_ACCEL_FIELD_NUMBER: _ClassVar[int]
    MAX_TURN_ACCEL_FIELD_NUMBER: _ClassVar[int]
    GOAL_TOLERANCE_FIELD_NUMBER: _ClassVar[int]
    WAYPOINT_TOLERANCE_FIELD_NUMBER: _ClassVar[int]
    TURN_IN_PLACE_FIELD_NUMBER: _ClassVar[int]
    HEADING_GAIN_FIELD_NUMBER: _ClassVar[int]
    SLOW_RADIUS_FIELD_NUMBER: _ClassVar[int]
    TIME_LIMIT_FIELD_NUMBER: _ClassVar[int]
    STUCK_TIME_FIELD_NUMBER: _ClassVar[int]
    MAX_DECISIONS_FIELD_NUMBER: _ClassVar[int]
    LIDAR_FOV_DEG_FIELD_NUMBER: _ClassVar[int]
    ODOMETRY_TRANSLATION_NOISE_FIELD_NUMBER: _ClassVar[int]
    ODOMETRY_HEADING_NOISE_FIELD_NUMBER: _ClassVar[int]
    ODOMETRY_TURN_NOISE_FIELD_NUMBER: _ClassVar[int]
    FOOTPRINT_LENGTH_FIELD_NUMBER: _ClassVar[int]
    FOOTPRINT_WIDTH_FIELD_NUMBER: _ClassVar[int]
    COMMAND_LATENCY_FIELD_NUMBER: _ClassVar[int]
    COMMAND_TIMEOUT_FIELD_NUMBER: _ClassVar[int]
    VELOCITY_LAG_FIELD_NUMBER: _ClassVar[int]
    SCAN_LATENCY_FIELD_NUMBER: _ClassVar[int]
    BODY_MARGIN_FIELD_NUMBER: _ClassVar[int]
    TURN_SLIP_FIELD_NUMBER: _ClassVar[int]
    WHEEL_NOISE_FIELD_NUMBER: _ClassVar[int]
    LIDAR_OFFSET_FIELD_NUMBER: _ClassVar[int]
    TRACTION_FIELD_NUMBER: _ClassVar[int]
    MASS_FIELD_NUMBER: _ClassVar[int]
    YAW_INERTIA_FIELD_NUMBER: _ClassVar[int]
    WHEELBASE_FIELD_NUMBER: _ClassVar[int]
    TRACK_FIELD_NUMBER: _ClassVar[int]
    WHEEL_SEPARATION_MULTIPLIER_FIELD_NUMBER: _ClassVar[int]
    CREEP_SPEED_FIELD_NUMBER: _ClassVar[int]
    COM_OFFSET_FIELD_NUMBER: _ClassVar[int]
    FRICTION_FIELD_NUMBER: _ClassVar[int]
    POSE_ESTIMATE_FIELD_NUMBER: _ClassVar[int]
    IMU_YAW_NOISE_FIELD_NUMBER: _ClassVar[int]
    IMU_YAW_DRIFT_FIELD_NUMBER: _ClassVar[int]
    IMU_RATE_NOISE_FIELD_NUMBER: _ClassVar[int]
    IMU_RATE_DRIFT_FIELD_NUMBER: _ClassVar[int]
    CLOCK_START_DISTANCE_FIELD_NUMBER: _ClassVar[int]
    ARRIVAL_TOLERANCE_FIELD_NUMBER: _ClassVar[int]
    COSTMAP_FOOTPRINT_LENGTH_FIELD_NUMBER: _ClassVar[int]
    COSTMAP_FOOTPRINT_WIDTH_FIELD_NUMBER: _ClassVar[int]
    dt: float
    scan_rate_hz: float
    beams: int
    range_min: float
    range_max: float
    range_noise_sd: float
    map_resolution: float
    log_odds_hit: float
    log_odds_miss: float
    log_odds_occupied: float
    log_odds_clamp: float
    footprint: float
    safety_margin: float
    max_speed: float
    max_turn_rate: float
    max_accel: float
    max_turn_accel: float
    goal_tolerance: float
    waypoint_tolerance: float
    turn_in_place: float
    heading_gain: float
    slow_radius: float
    time_limit: float
    stuck_time: float
    max_decisions: int
    lidar_fov_deg: float
    odometry_translation_noise: float
    odometry_heading_noise: float
    odometry_turn_noise: float
    footprint_length: float
    footprint_width: float
    command_latency: float
    command_timeout: float
    velocity_lag: float
    scan_latency: float
    body_margin: float
    turn_slip: float
    wheel_noise: float
    lidar_offset: float
    traction: float
    mass: float
    yaw_inertia: float
    wheelbase: float
    track: float
    wheel_separation_multiplier: float
    creep_speed: float
    com_offset: float
    friction: str
    pose_estimate: str
    imu_yaw_noise: float
    imu_yaw_drift: float
    imu_rate_noise: float
    imu_rate_drift: float
    clock_start_distance: float
    arrival_tolerance: float
    costmap_footprint_length: float
    costmap_footprint_width: float
    def __init__(self, dt: _Optional[float] = ..., scan_rate_hz: _Optional[float] = ..., beams: _Optional[int] = ..., range_min: _Optional[float] = ..., range_max: _Optional[float] = ..., range_noise_sd: _Optional[float] = ..., map_resolution: _Optional[float] = ..., log_odds_hit: _Optional[float] = ..., log_odds_miss: _Optional[float] = ..., log_odds_occupied: _Optional[float] = ..., log_odds_clamp: _Optional[float] = ..., footprint: _Optional[float] = ..., safety_margin: _Optional[float] = ..., max_speed: _Optional[float] = ..., max_turn_rate: _Optional[float] = ..., max_accel: _Optional[float] = ..., max_turn_accel: _Optional[float] = ..., goal_tolerance: _Optional[float] = ..., waypoint_tolerance: _Optional[float] = ..., turn_in_place: _Optional[float] = ..., heading_gain: _Optional[float] = ..., slow_radius: _Optional[float] = ..., time_limit: _Optional[float] = ..., stuck_time: _Optional[float] = ..., max_decisions: _Optional[int] = ..., lidar_fov_deg: _Optional[float] = ..., odometry_translation_noise: _Optional[float] = ..., odometry_heading_noise: _Optional[float] = ..., odometry_turn_noise: _Optional[float] = ..., footprint_length: _Optional[float] = ..., footprint_width: _Optional[float] = ..., command_latency: _Optional[float] = ..., command_timeout: _Optional[float] = ..., velocity_lag: _Optional[float] = ..., scan_latency: _Optional[float] = ..., body_margin: _Optional[float] = ..., turn_slip: _Optional[float] = ..., wheel_noise: _Optional[float] = ..., lidar_offset: _Optional[float] = ..., traction: _Optional[float] = ..., mass: _Optional[float] = ..., yaw_inertia: _Optional[float] = ..., wheelbase: _Optional[float] = ..., track: _Optional[float] = ..., wheel_separation_multiplier: _Optional[float] = ..., creep_speed: _Optional[float] = ..., com_offset: _Optional[float] = ..., friction: _Optional[str] = ..., pose_estimate: _Optional[str] = ..., imu_yaw_noise: _Optional[float] = ..., imu_yaw_drift: _Optional[float] = ..., imu_rate_noise: _Optional[float] = ..., imu_rate_drift: _Optional[float] = ..., clock_start_distance: _Optional[float] = ..., arrival_tolerance: _Optional[float] = ..., costmap_footprint_length: _Optional[float] = ..., costmap_footprint_width: _Optional[float] = ...) -> None: ...

class PlannerParams(_message.Message):
    __slots__ = ("population", "iterations", "inertia", "cognitive", "social", "search_radius", "obstacle_near", "diversity_low", "diversity_high", "via_points", "via_spread", "spline_samples", "oracle_clearance", "fringe_slack", "fast_corner_speed", "fast_crawl_speed", "fast_heading_tolerance")
    POPULATION_FIELD_NUMBER: _ClassVar[int]
    ITERATIONS_FIELD_NUMBER: _ClassVar[int]
    INERTIA_FIELD_NUMBER: _ClassVar[int]
    COGNITIVE_FIELD_NUMBER: _ClassVar[int]
    SOCIAL_FIELD_NUMBER: _ClassVar[int]
    SEARCH_RADIUS_FIELD_NUMBER: _ClassVar[int]
    OBSTACLE_NEAR_FIELD_NUMBER: _ClassVar[int]
    DIVERSITY_LOW_FIELD_NUMBER: _ClassVar[int]
    DIVERSITY_HIGH_FIELD_NUMBER: _ClassVar[int]
    VIA_POINTS_FIELD_NUMBER: _ClassVar[int]
    VIA_SPREAD_FIELD_NUMBER: _ClassVar[int]
    SPLINE_SAMPLES_FIELD_NUMBER: _ClassVar[int]
    ORACLE_CLEARANCE_FIELD_NUMBER: _ClassVar[int]
    FRINGE_SLACK_FIELD_NUMBER: _ClassVar[int]
    FAST_CORNER_SPEED_FIELD_NUMBER: _ClassVar[int]
    FAST_CRAWL_SPEED_FIELD_NUMBER: _ClassVar[int]
    FAST_HEADING_TOLERANCE_FIELD_NUMBER: _ClassVar[int]
    population: int
    iterations: int
    inertia: float
    cognitive: float
    social: float
    search_radius: float
    obstacle_near: float
    diversity_low: float
    diversity_high: float
    via_points: int
    via_spread: float
    spline_samples: int
    oracle_clearance: float
    fringe_slack: float
    fast_corner_speed: float
    fast_crawl_speed: float
    fast_heading_tolerance: float
    def __init__(self, population: _Optional[int] = ..., iterations: _Optional[int] = ..., inertia: _Optional[float] = ..., cognitive: _Optional[float] = ..., social: _Optional[float] = ..., search_radius: _Optional[float] = ..., obstacle_near: _Optional[float] = ..., diversity_low: _Optional[float] = ..., diversity_high: _Optional[float] = ..., via_points: _Optional[int] = ..., via_spread: _Optional[float] = ..., spline_samples: _Optional[int] = ..., oracle_clearance: _Optional[float] = ..., fringe_slack: _Optional[float] = ..., fast_corner_speed: _Optional[float] = ..., fast_crawl_speed: _Optional[float] = ..., fast_heading_tolerance: _Optional[float] = ...) -> None: ...

class Params(_message.Message):
    __slots__ = ("sim", "planner")
    SIM_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    sim: SimParams
    planner: PlannerParams
    def __init__(self, sim: _Optional[_Union[SimParams, _Mapping]] = ..., planner: _Optional[_Union[PlannerParams, _Mapping]] = ...) -> None: ...

class ExperimentSpec(_message.Message):
    __slots__ = ("worlds", "planners", "runs", "seed", "seeds", "robot", "params", "priority", "external")
    WORLDS_FIELD_NUMBER: _ClassVar[int]
    PLANNERS_FIELD_NUMBER: _ClassVar[int]
    RUNS_FIELD_NUMBER: _ClassVar[int]
    SEED_FIELD_NUMBER: _ClassVar[int]
    SEEDS_FIELD_NUMBER: _ClassVar[int]
    ROBOT_FIELD_NUMBER: _ClassVar[int]
    PARAMS_FIELD_NUMBER: _ClassVar[int]
    PRIORITY_FIELD_NUMBER: _ClassVar[int]
    EXTERNAL_FIELD_NUMBER: _ClassVar[int]
    worlds: _containers.RepeatedScalarFieldContainer[str]
    planners: _containers.RepeatedScalarFieldContainer[str]
    runs: int
    seed: int
    seeds: _containers.RepeatedScalarFieldContainer[int]
    robot: Robot
    params: Params
    priority: int
    external: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, worlds: _Optional[_Iterable[str]] = ..., planners: _Optional[_Iterable[str]] = ..., runs: _Optional[int] = ..., seed: _Optional[int] = ..., seeds: _Optional[_Iterable[int]] = ..., robot: _Optional[_Union[Robot, str]] = ..., params: _Optional[_Union[Params, _Mapping]] = ..., priority: _Optional[int] = ..., external: _Optional[_Iterable[str]] = ...) -> None: ...

class Point(_message.Message):
    __slots__ = ("x", "y")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ...) -> None: ...

class OrientedBox(_message.Message):
    __slots__ = ("center", "width", "height", "yaw")
    CENTER_FIELD_NUMBER: _ClassVar[int]
    WIDTH_FIELD_NUMBER: _ClassVar[int]
    HEIGHT_FIELD_NUMBER: _ClassVar[int]
    YAW_FIELD_NUMBER: _ClassVar[int]
    center: Point
    width: float
    height: float
    yaw: float
    def __init__(self, center: _Optional[_Union[Point, _Mapping]] = ..., width: _Optional[float] = ..., height: _Optional[float] = ..., yaw: _Optional[float] = ...) -> None: ...

class Bounds(_message.Message):
    __slots__ = ("min", "max")
    MIN_FIELD_NUMBER: _ClassVar[int]
    MAX_FIELD_NUMBER: _ClassVar[int]
    min: Point
    max: Point
    def __init__(self, min: _Optional[_Union[Point, _Mapping]] = ..., max: _Optional[_Union[Point, _Mapping]] = ...) -> None: ...

class World(_message.Message):
    __slots__ = ("name", "bounds", "start", "goal", "obstacles", "walls", "circle_obstacles", "circle_walls", "reference_path")
    NAME_FIELD_NUMBER: _ClassVar[int]
    BOUNDS_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    OBSTACLES_FIELD_NUMBER: _ClassVar[int]
    WALLS_FIELD_NUMBER: _ClassVar[int]
    CIRCLE_OBSTACLES_FIELD_NUMBER: _ClassVar[int]
    CIRCLE_WALLS_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_PATH_FIELD_NUMBER: _ClassVar[int]
    name: str
    bounds: Bounds
    start: Point
    goal: Point
    obstacles: _containers.RepeatedCompositeFieldContainer[OrientedBox]
    walls: _containers.RepeatedCompositeFieldContainer[OrientedBox]
    circle_obstacles: _containers.RepeatedCompositeFieldContainer[Circle]
    circle_walls: _containers.RepeatedCompositeFieldContainer[Circle]
    reference_path: _containers.RepeatedCompositeFieldContainer[Point]
    def __init__(self, name: _Optional[str] = ..., bounds: _Optional[_Union[Bounds, _Mapping]] = ..., start: _Optional[_Union[Point, _Mapping]] = ..., goal: _Optional[_Union[Point, _Mapping]] = ..., obstacles: _Optional[_Iterable[_Union[OrientedBox, _Mapping]]] = ..., walls: _Optional[_Iterable[_Union[OrientedBox, _Mapping]]] = ..., circle_obstacles: _Optional[_Iterable[_Union[Circle, _Mapping]]] = ..., circle_walls: _Optional[_Iterable[_Union[Circle, _Mapping]]] = ..., reference_path: _Optional[_Iterable[_Union[Point, _Mapping]]] = ...) -> None: ...

class Circle(_message.Message):
    __slots__ = ("center", "radius")
    CENTER_FIELD_NUMBER: _ClassVar[int]
    RADIUS_FIELD_NUMBER: _ClassVar[int]
    center: Point
    radius: float
    def __init__(self, center: _Optional[_Union[Point, _Mapping]] = ..., radius: _Optional[float] = ...) -> None: ...

class WorldEntry(_message.Message):
    __slots__ = ("id", "world", "builtin")
    ID_FIELD_NUMBER: _ClassVar[int]
    WORLD_FIELD_NUMBER: _ClassVar[int]
    BUILTIN_FIELD_NUMBER: _ClassVar[int]
    id: str
    world: World
    builtin: bool
    def __init__(self, id: _Optional[str] = ..., world: _Optional[_Union[World, _Mapping]] = ..., builtin: _Optional[bool] = ...) -> None: ...

class CreateWorldRequest(_message.Message):
    __slots__ = ("world", "sdf", "name", "start", "goal", "poses", "preset", "reference_npy")
    WORLD_FIELD_NUMBER: _ClassVar[int]
    SDF_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    POSES_FIELD_NUMBER: _ClassVar[int]
    PRESET_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_NPY_FIELD_NUMBER: _ClassVar[int]
    world: World
    sdf: str
    name: str
    start: Point
    goal: Point
    poses: str
    preset: str
    reference_npy: bytes
    def __init__(self, world: _Optional[_Union[World, _Mapping]] = ..., sdf: _Optional[str] = ..., name: _Optional[str] = ..., start: _Optional[_Union[Point, _Mapping]] = ..., goal: _Optional[_Union[Point, _Mapping]] = ..., poses: _Optional[str] = ..., preset: _Optional[str] = ..., reference_npy: _Optional[bytes] = ...) -> None: ...

class GetWorldRequest(_message.Message):
    __slots__ = ("id",)
    ID_FIELD_NUMBER: _ClassVar[int]
    id: str
    def __init__(self, id: _Optional[str] = ...) -> None: ...

class ListWorldsRequest(_message.Message):
    __slots__ = ("limit", "cursor")
    LIMIT_FIELD_NUMBER: _ClassVar[int]
    CURSOR_FIELD_NUMBER: _ClassVar[int]
    limit: int
    cursor: str
    def __init__(self, limit: _Optional[int] = ..., cursor: _Optional[str] = ...) -> None: ...

class ListWorldsResponse(_message.Message):
    __slots__ = ("worlds", "next")
    WORLDS_FIELD_NUMBER: _ClassVar[int]
    NEXT_FIELD_NUMBER: _ClassVar[int]
    worlds: _containers.RepeatedCompositeFieldContainer[WorldEntry]
    next: str
    def __init__(self, worlds: _Optional[_Iterable[_Union[WorldEntry, _Mapping]]] = ..., next: _Optional[str] = ...) -> None: ...

class SubmitRequest(_message.Message):
    __slots__ = ("worlds", "planners", "runs", "seed", "params", "priority", "seeds", "robot", "external")
    WORLDS_FIELD_NUMBER: _ClassVar[int]
    PLANNERS_FIELD_NUMBER: _ClassVar[int]
    RUNS_FIELD_NUMBER: _ClassVar[int]
    SEED_FIELD_NUMBER: _ClassVar[int]
    PARAMS_FIELD_NUMBER: _ClassVar[int]
    PRIORITY_FIELD_NUMBER: _ClassVar[int]
    SEEDS_FIELD_NUMBER: _ClassVar[int]
    ROBOT_FIELD_NUMBER: _ClassVar[int]
    EXTERNAL_FIELD_NUMBER: _ClassVar[int]
    worlds: _containers.RepeatedScalarFieldContainer[str]
    planners: _containers.RepeatedScalarFieldContainer[str]
    runs: int
    seed: int
    params: Params
    priority: int
    seeds: _containers.RepeatedScalarFieldContainer[int]
    robot: Robot
    external: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, worlds: _Optional[_Iterable[str]] = ..., planners: _Optional[_Iterable[str]] = ..., runs: _Optional[int] = ..., seed: _Optional[int] = ..., params: _Optional[_Union[Params, _Mapping]] = ..., priority: _Optional[int] = ..., seeds: _Optional[_Iterable[int]] = ..., robot: _Optional[_Union[Robot, str]] = ..., external: _Optional[_Iterable[str]] = ...) -> None: ...

class Progress(_message.Message):
    __slots__ = ("planned", "done", "failed")
    PLANNED_FIELD_NUMBER: _ClassVar[int]
    DONE_FIELD_NUMBER: _ClassVar[int]
    FAILED_FIELD_NUMBER: _ClassVar[int]
    planned: int
    done: int
    failed: int
    def __init__(self, planned: _Optional[int] = ..., done: _Optional[int] = ..., failed: _Optional[int] = ...) -> None: ...

class Experiment(_message.Message):
    __slots__ = ("id", "status", "progress", "worlds", "planners", "runs", "seed", "spec", "created_at")
    ID_FIELD_NUMBER: _ClassVar[int]
    STATUS_FIELD_NUMBER: _ClassVar[int]
    PROGRESS_FIELD_NUMBER: _ClassVar[int]
    WORLDS_FIELD_NUMBER: _ClassVar[int]
    PLANNERS_FIELD_NUMBER: _ClassVar[int]
    RUNS_FIELD_NUMBER: _ClassVar[int]
    SEED_FIELD_NUMBER: _ClassVar[int]
    SPEC_FIELD_NUMBER: _ClassVar[int]
    CREATED_AT_FIELD_NUMBER: _ClassVar[int]
    id: str
    status: ExperimentStatus
    progress: Progress
    worlds: _containers.RepeatedScalarFieldContainer[str]
    planners: _containers.RepeatedScalarFieldContainer[str]
    runs: int
    seed: int
    spec: ExperimentSpec
    created_at: str
    def __init__(self, id: _Optional[str] = ..., status: _Optional[_Union[ExperimentStatus, str]] = ..., progress: _Optional[_Union[Progress, _Mapping]] = ..., worlds: _Optional[_Iterable[str]] = ..., planners: _Optional[_Iterable[str]] = ..., runs: _Optional[int] = ..., seed: _Optional[int] = ..., spec: _Optional[_Union[ExperimentSpec, _Mapping]] = ..., created_at: _Optional[str] = ...) -> None: ...

class ExperimentProgress(_message.Message):
    __slots__ = ("id", "status", "progress")
    ID_FIELD_NUMBER: _ClassVar[int]
    STATUS_FIELD_NUMBER: _ClassVar[int]
    PROGRESS_FIELD_NUMBER: _ClassVar[int]
    id: str
    status: ExperimentStatus
    progress: Progress
    def __init__(self, id: _Optional[str] = ..., status: _Optional[_Union[ExperimentStatus, str]] = ..., progress: _Optional[_Union[Progress, _Mapping]] = ...) -> None: ...

class GetExperimentRequest(_message.Message):
    __slots__ = ("id",)
    ID_FIELD_NUMBER: _ClassVar[int]
    id: str
    def __init__(self, id: _Optional[str] = ...) -> None: ...

class ListExperimentsRequest(_message.Message):
    __slots__ = ("page_size", "page_token", "status", "since")
    PAGE_SIZE_FIELD_NUMBER: _ClassVar[int]
    PAGE_TOKEN_FIELD_NUMBER: _ClassVar[int]
    STATUS_FIELD_NUMBER: _ClassVar[int]
    SINCE_FIELD_NUMBER: _ClassVar[int]
    page_size: int
    page_token: str
    status: ExperimentStatus
    since: str
    def __init__(self, page_size: _Optional[int] = ..., page_token: _Optional[str] = ..., status: _Optional[_Union[ExperimentStatus, str]] = ..., since: _Optional[str] = ...) -> None: ...

class ListExperimentsResponse(_message.Message):
    __slots__ = ("experiments", "next_page_token")
    EXPERIMENTS_FIELD_NUMBER: _ClassVar[int]
    NEXT_PAGE_TOKEN_FIELD_NUMBER: _ClassVar[int]
    experiments: _containers.RepeatedCompositeFieldContainer[Experiment]
    next_page_token: str
    def __init__(self, experiments: _Optional[_Iterable[_Union[Experiment, _Mapping]]] = ..., next_page_token: _Optional[str] = ...) -> None: ...

class PaperMetrics(_message.Message):
    __slots__ = ("length", "smoothness", "safety")
    LENGTH_FIELD_NUMBER: _ClassVar[int]
    SMOOTHNESS_FIELD_NUMBER: _ClassVar[int]
    SAFETY_FIELD_NUMBER: _ClassVar[int]
    length: float
    smoothness: float
    safety: float
    def __init__(self, length: _Optional[float] = ..., smoothness: _Optional[float] = ..., safety: _Optional[float] = ...) -> None: ...

class ExactMetrics(_message.Message):
    __slots__ = ("length", "smoothness", "max_turn", "clearance", "margin")
    LENGTH_FIELD_NUMBER: _ClassVar[int]
    SMOOTHNESS_FIELD_NUMBER: _ClassVar[int]
    MAX_TURN_FIELD_NUMBER: _ClassVar[int]
    CLEARANCE_FIELD_NUMBER: _ClassVar[int]
    MARGIN_FIELD_NUMBER: _ClassVar[int]
    length: float
    smoothness: float
    max_turn: float
    clearance: float
    margin: float
    def __init__(self, length: _Optional[float] = ..., smoothness: _Optional[float] = ..., max_turn: _Optional[float] = ..., clearance: _Optional[float] = ..., margin: _Optional[float] = ...) -> None: ...

class TrajectoryPoint(_message.Message):
    __slots__ = ("t", "x", "y", "theta")
    T_FIELD_NUMBER: _ClassVar[int]
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    THETA_FIELD_NUMBER: _ClassVar[int]
    t: float
    x: float
    y: float
    theta: float
    def __init__(self, t: _Optional[float] = ..., x: _Optional[float] = ..., y: _Optional[float] = ..., theta: _Optional[float] = ...) -> None: ...

class RunStats(_message.Message):
    __slots__ = ("decisions", "pso_iterations", "grid_searches", "expansions", "fallbacks", "replans", "scans", "steps", "pose_error_m", "clock_start_s", "rollouts")
    DECISIONS_FIELD_NUMBER: _ClassVar[int]
    PSO_ITERATIONS_FIELD_NUMBER: _ClassVar[int]
    GRID_SEARCHES_FIELD_NUMBER: _ClassVar[int]
    EXPANSIONS_FIELD_NUMBER: _ClassVar[int]
    FALLBACKS_FIELD_NUMBER: _ClassVar[int]
    REPLANS_FIELD_NUMBER: _ClassVar[int]
    SCANS_FIELD_NUMBER: _ClassVar[int]
    STEPS_FIELD_NUMBER: _ClassVar[int]
    POSE_ERROR_M_FIELD_NUMBER: _ClassVar[int]
    CLOCK_START_S_FIELD_NUMBER: _ClassVar[int]
    ROLLOUTS_FIELD_NUMBER: _ClassVar[int]
    decisions: int
    pso_iterations: int
    grid_searches: int
    expansions: int
    fallbacks: int
    replans: int
    scans: int
    steps: int
    pose_error_m: float
    clock_start_s: float
    rollouts: int
    def __init__(self, decisions: _Optional[int] = ..., pso_iterations: _Optional[int] = ..., grid_searches: _Optional[int] = ..., expansions: _Optional[int] = ..., fallbacks: _Optional[int] = ..., replans: _Optional[int] = ..., scans: _Optional[int] = ..., steps: _Optional[int] = ..., pose_error_m: _Optional[float] = ..., clock_start_s: _Optional[float] = ..., rollouts: _Optional[int] = ...) -> None: ...

class Run(_message.Message):
    __slots__ = ("world", "planner", "run_index", "seed", "outcome", "path", "paper", "exact", "trajectory_exact", "oracle_length", "length_ratio", "sim_time_s", "wall_ms", "trajectory", "stats")
    WORLD_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    RUN_INDEX_FIELD_NUMBER: _ClassVar[int]
    SEED_FIELD_NUMBER: _ClassVar[int]
    OUTCOME_FIELD_NUMBER: _ClassVar[int]
    PATH_FIELD_NUMBER: _ClassVar[int]
    PAPER_FIELD_NUMBER: _ClassVar[int]
    EXACT_FIELD_NUMBER: _ClassVar[int]
    TRAJECTORY_EXACT_FIELD_NUMBER: _ClassVar[int]
    ORACLE_LENGTH_FIELD_NUMBER: _ClassVar[int]
    LENGTH_RATIO_FIELD_NUMBER: _ClassVar[int]
    SIM_TIME_S_FIELD_NUMBER: _ClassVar[int]
    WALL_MS_FIELD_NUMBER: _ClassVar[int]
    TRAJECTORY_FIELD_NUMBER: _ClassVar[int]
    STATS_FIELD_NUMBER: _ClassVar[int]
    world: str
    planner: str
    run_index: int
    seed: int
    outcome: Outcome
    path: _containers.RepeatedCompositeFieldContainer[Point]
    paper: PaperMetrics
    exact: ExactMetrics
    trajectory_exact: ExactMetrics
    oracle_length: float
    length_ratio: float
    sim_time_s: float
    wall_ms: float
    trajectory: _containers.RepeatedCompositeFieldContainer[TrajectoryPoint]
    stats: RunStats
    def __init__(self, world: _Optional[str] = ..., planner: _Optional[str] = ..., run_index: _Optional[int] = ..., seed: _Optional[int] = ..., outcome: _Optional[_Union[Outcome, str]] = ..., path: _Optional[_Iterable[_Union[Point, _Mapping]]] = ..., paper: _Optional[_Union[PaperMetrics, _Mapping]] = ..., exact: _Optional[_Union[ExactMetrics, _Mapping]] = ..., trajectory_exact: _Optional[_Union[ExactMetrics, _Mapping]] = ..., oracle_length: _Optional[float] = ..., length_ratio: _Optional[float] = ..., sim_time_s: _Optional[float] = ..., wall_ms: _Optional[float] = ..., trajectory: _Optional[_Iterable[_Union[TrajectoryPoint, _Mapping]]] = ..., stats: _Optional[_Union[RunStats, _Mapping]] = ...) -> None: ...

class ListRunsRequest(_message.Message):
    __slots__ = ("id", "world", "planner", "limit", "cursor", "include_trajectory", "outcome")
    ID_FIELD_NUMBER: _ClassVar[int]
    WORLD_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    LIMIT_FIELD_NUMBER: _ClassVar[int]
    CURSOR_FIELD_NUMBER: _ClassVar[int]
    INCLUDE_TRAJECTORY_FIELD_NUMBER: _ClassVar[int]
    OUTCOME_FIELD_NUMBER: _ClassVar[int]
    id: str
    world: str
    planner: str
    limit: int
    cursor: str
    include_trajectory: bool
    outcome: Outcome
    def __init__(self, id: _Optional[str] = ..., world: _Optional[str] = ..., planner: _Optional[str] = ..., limit: _Optional[int] = ..., cursor: _Optional[str] = ..., include_trajectory: _Optional[bool] = ..., outcome: _Optional[_Union[Outcome, str]] = ...) -> None: ...

class ListRunsResponse(_message.Message):
    __slots__ = ("runs", "next", "matched")
    RUNS_FIELD_NUMBER: _ClassVar[int]
    NEXT_FIELD_NUMBER: _ClassVar[int]
    MATCHED_FIELD_NUMBER: _ClassVar[int]
    runs: _containers.RepeatedCompositeFieldContainer[Run]
    next: str
    matched: int
    def __init__(self, runs: _Optional[_Iterable[_Union[Run, _Mapping]]] = ..., next: _Optional[str] = ..., matched: _Optional[int] = ...) -> None: ...

class ParetoRequest(_message.Message):
    __slots__ = ("id", "metrics")
    ID_FIELD_NUMBER: _ClassVar[int]
    METRICS_FIELD_NUMBER: _ClassVar[int]
    id: str
    metrics: MetricSet
    def __init__(self, id: _Optional[str] = ..., metrics: _Optional[_Union[MetricSet, str]] = ...) -> None: ...

class Front(_message.Message):
    __slots__ = ("world", "planner", "front", "best", "solution", "path")
    WORLD_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    FRONT_FIELD_NUMBER: _ClassVar[int]
    BEST_FIELD_NUMBER: _ClassVar[int]
    SOLUTION_FIELD_NUMBER: _ClassVar[int]
    PATH_FIELD_NUMBER: _ClassVar[int]
    world: str
    planner: str
    front: _containers.RepeatedScalarFieldContainer[int]
    best: int
    solution: _containers.RepeatedScalarFieldContainer[float]
    path: _containers.RepeatedCompositeFieldContainer[Point]
    def __init__(self, world: _Optional[str] = ..., planner: _Optional[str] = ..., front: _Optional[_Iterable[int]] = ..., best: _Optional[int] = ..., solution: _Optional[_Iterable[float]] = ..., path: _Optional[_Iterable[_Union[Point, _Mapping]]] = ...) -> None: ...

class ParetoResponse(_message.Message):
    __slots__ = ("metrics", "fronts")
    METRICS_FIELD_NUMBER: _ClassVar[int]
    FRONTS_FIELD_NUMBER: _ClassVar[int]
    metrics: MetricSet
    fronts: _containers.RepeatedCompositeFieldContainer[Front]
    def __init__(self, metrics: _Optional[_Union[MetricSet, str]] = ..., fronts: _Optional[_Iterable[_Union[Front, _Mapping]]] = ...) -> None: ...

class TTestsRequest(_message.Message):
    __slots__ = ("id", "metrics", "reference")
    ID_FIELD_NUMBER: _ClassVar[int]
    METRICS_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_FIELD_NUMBER: _ClassVar[int]
    id: str
    metrics: MetricSet
    reference: str
    def __init__(self, id: _Optional[str] = ..., metrics: _Optional[_Union[MetricSet, str]] = ..., reference: _Optional[str] = ...) -> None: ...

class TestResult(_message.Message):
    __slots__ = ("t", "df", "p", "error")
    T_FIELD_NUMBER: _ClassVar[int]
    DF_FIELD_NUMBER: _ClassVar[int]
    P_FIELD_NUMBER: _ClassVar[int]
    ERROR_FIELD_NUMBER: _ClassVar[int]
    t: float
    df: float
    p: float
    error: str
    def __init__(self, t: _Optional[float] = ..., df: _Optional[float] = ..., p: _Optional[float] = ..., error: _Optional[str] = ...) -> None: ...

class TTestRow(_message.Message):
    __slots__ = ("world", "metric", "opponent", "reference_mean", "reference_sd", "opponent_mean", "opponent_sd", "student", "welch", "paired")
    WORLD_FIELD_NUMBER: _ClassVar[int]
    METRIC_FIELD_NUMBER: _ClassVar[int]
    OPPONENT_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_MEAN_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_SD_FIELD_NUMBER: _ClassVar[int]
    OPPONENT_MEAN_FIELD_NUMBER: _ClassVar[int]
    OPPONENT_SD_FIELD_NUMBER: _ClassVar[int]
    STUDENT_FIELD_NUMBER: _ClassVar[int]
    WELCH_FIELD_NUMBER: _ClassVar[int]
    PAIRED_FIELD_NUMBER: _ClassVar[int]
    world: str
    metric: Metric
    opponent: str
    reference_mean: float
    reference_sd: float
    opponent_mean: float
    opponent_sd: float
    student: TestResult
    welch: TestResult
    paired: TestResult
    def __init__(self, world: _Optional[str] = ..., metric: _Optional[_Union[Metric, str]] = ..., opponent: _Optional[str] = ..., reference_mean: _Optional[float] = ..., reference_sd: _Optional[float] = ..., opponent_mean: _Optional[float] = ..., opponent_sd: _Optional[float] = ..., student: _Optional[_Union[TestResult, _Mapping]] = ..., welch: _Optional[_Union[TestResult, _Mapping]] = ..., paired: _Optional[_Union[TestResult, _Mapping]] = ...) -> None: ...

class KindCounts(_message.Message):
    __slots__ = ("student", "welch", "paired")
    STUDENT_FIELD_NUMBER: _ClassVar[int]
    WELCH_FIELD_NUMBER: _ClassVar[int]
    PAIRED_FIELD_NUMBER: _ClassVar[int]
    student: int
    welch: int
    paired: int
    def __init__(self, student: _Optional[int] = ..., welch: _Optional[int] = ..., paired: _Optional[int] = ...) -> None: ...

class TTestSummary(_message.Message):
    __slots__ = ("reference", "alpha", "tests", "better", "worse", "text")
    REFERENCE_FIELD_NUMBER: _ClassVar[int]
    ALPHA_FIELD_NUMBER: _ClassVar[int]
    TESTS_FIELD_NUMBER: _ClassVar[int]
    BETTER_FIELD_NUMBER: _ClassVar[int]
    WORSE_FIELD_NUMBER: _ClassVar[int]
    TEXT_FIELD_NUMBER: _ClassVar[int]
    reference: str
    alpha: float
    tests: int
    better: KindCounts
    worse: KindCounts
    text: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, reference: _Optional[str] = ..., alpha: _Optional[float] = ..., tests: _Optional[int] = ..., better: _Optional[_Union[KindCounts, _Mapping]] = ..., worse: _Optional[_Union[KindCounts, _Mapping]] = ..., text: _Optional[_Iterable[str]] = ...) -> None: ...

class RankTest(_message.Message):
    __slots__ = ("statistic", "p")
    STATISTIC_FIELD_NUMBER: _ClassVar[int]
    P_FIELD_NUMBER: _ClassVar[int]
    statistic: float
    p: float
    def __init__(self, statistic: _Optional[float] = ..., p: _Optional[float] = ...) -> None: ...

class Interval(_message.Message):
    __slots__ = ("low", "high")
    LOW_FIELD_NUMBER: _ClassVar[int]
    HIGH_FIELD_NUMBER: _ClassVar[int]
    low: float
    high: float
    def __init__(self, low: _Optional[float] = ..., high: _Optional[float] = ...) -> None: ...

class StatsRow(_message.Message):
    __slots__ = ("world", "metric", "opponent", "n_reference", "n_opponent", "mean_reference", "mean_opponent", "sd_reference", "sd_opponent", "median_reference", "median_opponent", "student", "welch", "paired", "mann_whitney", "wilcoxon", "a12", "cliffs_delta", "hedges_g", "mean_diff_ci95", "median_ci95_reference", "median_ci95_opponent", "p_holm_welch", "p_holm_mann_whitney", "verdict")
    WORLD_FIELD_NUMBER: _ClassVar[int]
    METRIC_FIELD_NUMBER: _ClassVar[int]
    OPPONENT_FIELD_NUMBER: _ClassVar[int]
    N_REFERENCE_FIELD_NUMBER: _ClassVar[int]
    N_OPPONENT_FIELD_NUMBER: _ClassVar[int]
    MEAN_REFERENCE_FIELD_NUMBER: _ClassVar[int]
    MEAN_OPPONENT_FIELD_NUMBER: _ClassVar[int]
    SD_REFERENCE_FIELD_NUMBER: _ClassVar[int]
    SD_OPPONENT_FIELD_NUMBER: _ClassVar[int]
    MEDIAN_REFERENCE_FIELD_NUMBER: _ClassVar[int]
    MEDIAN_OPPONENT_FIELD_NUMBER: _ClassVar[int]
    STUDENT_FIELD_NUMBER: _ClassVar[int]
    WELCH_FIELD_NUMBER: _ClassVar[int]
    PAIRED_FIELD_NUMBER: _ClassVar[int]
    MANN_WHITNEY_FIELD_NUMBER: _ClassVar[int]
    WILCOXON_FIELD_NUMBER: _ClassVar[int]
    A12_FIELD_NUMBER: _ClassVar[int]
    CLIFFS_DELTA_FIELD_NUMBER: _ClassVar[int]
    HEDGES_G_FIELD_NUMBER: _ClassVar[int]
    MEAN_DIFF_CI95_FIELD_NUMBER: _ClassVar[int]
    MEDIAN_CI95_REFERENCE_FIELD_NUMBER: _ClassVar[int]
    MEDIAN_CI95_OPPONENT_FIELD_NUMBER: _ClassVar[int]
    P_HOLM_WELCH_FIELD_NUMBER: _ClassVar[int]
    P_HOLM_MANN_WHITNEY_FIELD_NUMBER: _ClassVar[int]
    VERDICT_FIELD_NUMBER: _ClassVar[int]
    world: str
    metric: Metric
    opponent: str
    n_reference: int
    n_opponent: int
    mean_reference: float
    mean_opponent: float
    sd_reference: float
    sd_opponent: float
    median_reference: float
    median_opponent: float
    student: TestResult
    welch: TestResult
    paired: TestResult
    mann_whitney: RankTest
    wilcoxon: RankTest
    a12: float
    cliffs_delta: float
    hedges_g: float
    mean_diff_ci95: Interval
    median_ci95_reference: Interval
    median_ci95_opponent: Interval
    p_holm_welch: float
    p_holm_mann_whitney: float
    verdict: str
    def __init__(self, world: _Optional[str] = ..., metric: _Optional[_Union[Metric, str]] = ..., opponent: _Optional[str] = ..., n_reference: _Optional[int] = ..., n_opponent: _Optional[int] = ..., mean_reference: _Optional[float] = ..., mean_opponent: _Optional[float] = ..., sd_reference: _Optional[float] = ..., sd_opponent: _Optional[float] = ..., median_reference: _Optional[float] = ..., median_opponent: _Optional[float] = ..., student: _Optional[_Union[TestResult, _Mapping]] = ..., welch: _Optional[_Union[TestResult, _Mapping]] = ..., paired: _Optional[_Union[TestResult, _Mapping]] = ..., mann_whitney: _Optional[_Union[RankTest, _Mapping]] = ..., wilcoxon: _Optional[_Union[RankTest, _Mapping]] = ..., a12: _Optional[float] = ..., cliffs_delta: _Optional[float] = ..., hedges_g: _Optional[float] = ..., mean_diff_ci95: _Optional[_Union[Interval, _Mapping]] = ..., median_ci95_reference: _Optional[_Union[Interval, _Mapping]] = ..., median_ci95_opponent: _Optional[_Union[Interval, _Mapping]] = ..., p_holm_welch: _Optional[float] = ..., p_holm_mann_whitney: _Optional[float] = ..., verdict: _Optional[str] = ...) -> None: ...

class SuccessRow(_message.Message):
    __slots__ = ("world", "planner", "reached", "runs", "success_ci95", "fisher_p")
    WORLD_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    REACHED_FIELD_NUMBER: _ClassVar[int]
    RUNS_FIELD_NUMBER: _ClassVar[int]
    SUCCESS_CI95_FIELD_NUMBER: _ClassVar[int]
    FISHER_P_FIELD_NUMBER: _ClassVar[int]
    world: str
    planner: str
    reached: int
    runs: int
    success_ci95: Interval
    fisher_p: float
    def __init__(self, world: _Optional[str] = ..., planner: _Optional[str] = ..., reached: _Optional[int] = ..., runs: _Optional[int] = ..., success_ci95: _Optional[_Union[Interval, _Mapping]] = ..., fisher_p: _Optional[float] = ...) -> None: ...

class VerdictShare(_message.Message):
    __slots__ = ("verdict", "seeds", "fraction")
    VERDICT_FIELD_NUMBER: _ClassVar[int]
    SEEDS_FIELD_NUMBER: _ClassVar[int]
    FRACTION_FIELD_NUMBER: _ClassVar[int]
    verdict: str
    seeds: _containers.RepeatedScalarFieldContainer[int]
    fraction: float
    def __init__(self, verdict: _Optional[str] = ..., seeds: _Optional[_Iterable[int]] = ..., fraction: _Optional[float] = ...) -> None: ...

class StabilityRow(_message.Message):
    __slots__ = ("world", "metric", "opponent", "pooled", "pooled_fraction", "verdicts", "same_direction_fraction")
    WORLD_FIELD_NUMBER: _ClassVar[int]
    METRIC_FIELD_NUMBER: _ClassVar[int]
    OPPONENT_FIELD_NUMBER: _ClassVar[int]
    POOLED_FIELD_NUMBER: _ClassVar[int]
    POOLED_FRACTION_FIELD_NUMBER: _ClassVar[int]
    VERDICTS_FIELD_NUMBER: _ClassVar[int]
    SAME_DIRECTION_FRACTION_FIELD_NUMBER: _ClassVar[int]
    world: str
    metric: Metric
    opponent: str
    pooled: str
    pooled_fraction: float
    verdicts: _containers.RepeatedCompositeFieldContainer[VerdictShare]
    same_direction_fraction: float
    def __init__(self, world: _Optional[str] = ..., metric: _Optional[_Union[Metric, str]] = ..., opponent: _Optional[str] = ..., pooled: _Optional[str] = ..., pooled_fraction: _Optional[float] = ..., verdicts: _Optional[_Iterable[_Union[VerdictShare, _Mapping]]] = ..., same_direction_fraction: _Optional[float] = ...) -> None: ...

class StatsResponse(_message.Message):
    __slots__ = ("metrics", "reference", "rows", "success", "stability")
    METRICS_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_FIELD_NUMBER: _ClassVar[int]
    ROWS_FIELD_NUMBER: _ClassVar[int]
    SUCCESS_FIELD_NUMBER: _ClassVar[int]
    STABILITY_FIELD_NUMBER: _ClassVar[int]
    metrics: MetricSet
    reference: str
    rows: _containers.RepeatedCompositeFieldContainer[StatsRow]
    success: _containers.RepeatedCompositeFieldContainer[SuccessRow]
    stability: _containers.RepeatedCompositeFieldContainer[StabilityRow]
    def __init__(self, metrics: _Optional[_Union[MetricSet, str]] = ..., reference: _Optional[str] = ..., rows: _Optional[_Iterable[_Union[StatsRow, _Mapping]]] = ..., success: _Optional[_Iterable[_Union[SuccessRow, _Mapping]]] = ..., stability: _Optional[_Iterable[_Union[StabilityRow, _Mapping]]] = ...) -> None: ...

class TTestsResponse(_message.Message):
    __slots__ = ("metrics", "reference", "rows", "summary")
    METRICS_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_FIELD_NUMBER: _ClassVar[int]
    ROWS_FIELD_NUMBER: _ClassVar[int]
    SUMMARY_FIELD_NUMBER: _ClassVar[int]
    metrics: MetricSet
    reference: str
    rows: _containers.RepeatedCompositeFieldContainer[TTestRow]
    summary: TTestSummary
    def __init__(self, metrics: _Optional[_Union[MetricSet, str]] = ..., reference: _Optional[str] = ..., rows: _Optional[_Iterable[_Union[TTestRow, _Mapping]]] = ..., summary: _Optional[_Union[TTestSummary, _Mapping]] = ...) -> None: ...

class BarnRun(_message.Message):
    __slots__ = ("world", "planner", "run_index", "outcome", "time_s", "score", "length", "oracle_length")
    WORLD_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    RUN_INDEX_FIELD_NUMBER: _ClassVar[int]
    OUTCOME_FIELD_NUMBER: _ClassVar[int]
    TIME_S_FIELD_NUMBER: _ClassVar[int]
    SCORE_FIELD_NUMBER: _ClassVar[int]
    LENGTH_FIELD_NUMBER: _ClassVar[int]
    ORACLE_LENGTH_FIELD_NUMBER: _ClassVar[int]
    world: str
    planner: str
    run_index: int
    outcome: Outcome
    time_s: float
    score: float
    length: float
    oracle_length: float
    def __init__(self, world: _Optional[str] = ..., planner: _Optional[str] = ..., run_index: _Optional[int] = ..., outcome: _Optional[_Union[Outcome, str]] = ..., time_s: _Optional[float] = ..., score: _Optional[float] = ..., length: _Optional[float] = ..., oracle_length: _Optional[float] = ...) -> None: ...

class BarnSummary(_message.Message):
    __slots__ = ("planner", "worlds", "runs", "success", "collision", "timeout", "other", "mean_time_s", "mean_score", "success_ci95", "score_ci95")
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    WORLDS_FIELD_NUMBER: _ClassVar[int]
    RUNS_FIELD_NUMBER: _ClassVar[int]
    SUCCESS_FIELD_NUMBER: _ClassVar[int]
    COLLISION_FIELD_NUMBER: _ClassVar[int]
    TIMEOUT_FIELD_NUMBER: _ClassVar[int]
    OTHER_FIELD_NUMBER: _ClassVar[int]
    MEAN_TIME_S_FIELD_NUMBER: _ClassVar[int]
    MEAN_SCORE_FIELD_NUMBER: _ClassVar[int]
    SUCCESS_CI95_FIELD_NUMBER: _ClassVar[int]
    SCORE_CI95_FIELD_NUMBER: _ClassVar[int]
    planner: str
    worlds: int
    runs: int
    success: float
    collision: float
    timeout: float
    other: float
    mean_time_s: float
    mean_score: float
    success_ci95: Interval
    score_ci95: Interval
    def __init__(self, planner: _Optional[str] = ..., worlds: _Optional[int] = ..., runs: _Optional[int] = ..., success: _Optional[float] = ..., collision: _Optional[float] = ..., timeout: _Optional[float] = ..., other: _Optional[float] = ..., mean_time_s: _Optional[float] = ..., mean_score: _Optional[float] = ..., success_ci95: _Optional[_Union[Interval, _Mapping]] = ..., score_ci95: _Optional[_Union[Interval, _Mapping]] = ...) -> None: ...

class BarnWorldRow(_message.Message):
    __slots__ = ("world", "planner", "difficulty", "optimal_time_s", "success", "mean_score")
    WORLD_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    DIFFICULTY_FIELD_NUMBER: _ClassVar[int]
    OPTIMAL_TIME_S_FIELD_NUMBER: _ClassVar[int]
    SUCCESS_FIELD_NUMBER: _ClassVar[int]
    MEAN_SCORE_FIELD_NUMBER: _ClassVar[int]
    world: str
    planner: str
    difficulty: float
    optimal_time_s: float
    success: float
    mean_score: float
    def __init__(self, world: _Optional[str] = ..., planner: _Optional[str] = ..., difficulty: _Optional[float] = ..., optimal_time_s: _Optional[float] = ..., success: _Optional[float] = ..., mean_score: _Optional[float] = ...) -> None: ...

class BarnFailure(_message.Message):
    __slots__ = ("planner", "outcome", "runs", "worlds", "first_world", "first_run_index")
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    OUTCOME_FIELD_NUMBER: _ClassVar[int]
    RUNS_FIELD_NUMBER: _ClassVar[int]
    WORLDS_FIELD_NUMBER: _ClassVar[int]
    FIRST_WORLD_FIELD_NUMBER: _ClassVar[int]
    FIRST_RUN_INDEX_FIELD_NUMBER: _ClassVar[int]
    planner: str
    outcome: Outcome
    runs: int
    worlds: int
    first_world: str
    first_run_index: int
    def __init__(self, planner: _Optional[str] = ..., outcome: _Optional[_Union[Outcome, str]] = ..., runs: _Optional[int] = ..., worlds: _Optional[int] = ..., first_world: _Optional[str] = ..., first_run_index: _Optional[int] = ...) -> None: ...

class BarnReport(_message.Message):
    __slots__ = ("runs", "summary", "worlds", "failures")
    RUNS_FIELD_NUMBER: _ClassVar[int]
    SUMMARY_FIELD_NUMBER: _ClassVar[int]
    WORLDS_FIELD_NUMBER: _ClassVar[int]
    FAILURES_FIELD_NUMBER: _ClassVar[int]
    runs: _containers.RepeatedCompositeFieldContainer[BarnRun]
    summary: _containers.RepeatedCompositeFieldContainer[BarnSummary]
    worlds: _containers.RepeatedCompositeFieldContainer[BarnWorldRow]
    failures: _containers.RepeatedCompositeFieldContainer[BarnFailure]
    def __init__(self, runs: _Optional[_Iterable[_Union[BarnRun, _Mapping]]] = ..., summary: _Optional[_Iterable[_Union[BarnSummary, _Mapping]]] = ..., worlds: _Optional[_Iterable[_Union[BarnWorldRow, _Mapping]]] = ..., failures: _Optional[_Iterable[_Union[BarnFailure, _Mapping]]] = ...) -> None: ...

class PlanRequest(_message.Message):
    __slots__ = ("world_id", "world", "planner", "seed", "run_index", "start", "goal", "params", "include_trajectory", "robot")
    WORLD_ID_FIELD_NUMBER: _ClassVar[int]
    WORLD_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    SEED_FIELD_NUMBER: _ClassVar[int]
    RUN_INDEX_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    PARAMS_FIELD_NUMBER: _ClassVar[int]
    INCLUDE_TRAJECTORY_FIELD_NUMBER: _ClassVar[int]
    ROBOT_FIELD_NUMBER: _ClassVar[int]
    world_id: str
    world: World
    planner: str
    seed: int
    run_index: int
    start: Point
    goal: Point
    params: Params
    include_trajectory: bool
    robot: Robot
    def __init__(self, world_id: _Optional[str] = ..., world: _Optional[_Union[World, _Mapping]] = ..., planner: _Optional[str] = ..., seed: _Optional[int] = ..., run_index: _Optional[int] = ..., start: _Optional[_Union[Point, _Mapping]] = ..., goal: _Optional[_Union[Point, _Mapping]] = ..., params: _Optional[_Union[Params, _Mapping]] = ..., include_trajectory: _Optional[bool] = ..., robot: _Optional[_Union[Robot, str]] = ...) -> None: ...

class EvaluateRequest(_message.Message):
    __slots__ = ("world_id", "world", "path")
    WORLD_ID_FIELD_NUMBER: _ClassVar[int]
    WORLD_FIELD_NUMBER: _ClassVar[int]
    PATH_FIELD_NUMBER: _ClassVar[int]
    world_id: str
    world: World
    path: _containers.RepeatedCompositeFieldContainer[Point]
    def __init__(self, world_id: _Optional[str] = ..., world: _Optional[_Union[World, _Mapping]] = ..., path: _Optional[_Iterable[_Union[Point, _Mapping]]] = ...) -> None: ...

class EvaluateResponse(_message.Message):
    __slots__ = ("paper", "exact")
    PAPER_FIELD_NUMBER: _ClassVar[int]
    EXACT_FIELD_NUMBER: _ClassVar[int]
    paper: PaperMetrics
    exact: ExactMetrics
    def __init__(self, paper: _Optional[_Union[PaperMetrics, _Mapping]] = ..., exact: _Optional[_Union[ExactMetrics, _Mapping]] = ...) -> None: ...

class OccupancyGrid(_message.Message):
    __slots__ = ("name", "info", "data")
    NAME_FIELD_NUMBER: _ClassVar[int]
    INFO_FIELD_NUMBER: _ClassVar[int]
    DATA_FIELD_NUMBER: _ClassVar[int]
    name: str
    info: MapMetaData
    data: bytes
    def __init__(self, name: _Optional[str] = ..., info: _Optional[_Union[MapMetaData, _Mapping]] = ..., data: _Optional[bytes] = ...) -> None: ...

class MapMetaData(_message.Message):
    __slots__ = ("resolution", "width", "height", "origin", "origin_yaw")
    RESOLUTION_FIELD_NUMBER: _ClassVar[int]
    WIDTH_FIELD_NUMBER: _ClassVar[int]
    HEIGHT_FIELD_NUMBER: _ClassVar[int]
    ORIGIN_FIELD_NUMBER: _ClassVar[int]
    ORIGIN_YAW_FIELD_NUMBER: _ClassVar[int]
    resolution: float
    width: int
    height: int
    origin: Point
    origin_yaw: float
    def __init__(self, resolution: _Optional[float] = ..., width: _Optional[int] = ..., height: _Optional[int] = ..., origin: _Optional[_Union[Point, _Mapping]] = ..., origin_yaw: _Optional[float] = ...) -> None: ...

class RosMapFiles(_message.Message):
    __slots__ = ("yaml", "image", "name")
    YAML_FIELD_NUMBER: _ClassVar[int]
    IMAGE_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    yaml: str
    image: bytes
    name: str
    def __init__(self, yaml: _Optional[str] = ..., image: _Optional[bytes] = ..., name: _Optional[str] = ...) -> None: ...

class CreateMapRequest(_message.Message):
    __slots__ = ("map", "ros")
    MAP_FIELD_NUMBER: _ClassVar[int]
    ROS_FIELD_NUMBER: _ClassVar[int]
    map: OccupancyGrid
    ros: RosMapFiles
    def __init__(self, map: _Optional[_Union[OccupancyGrid, _Mapping]] = ..., ros: _Optional[_Union[RosMapFiles, _Mapping]] = ...) -> None: ...

class MapSummary(_message.Message):
    __slots__ = ("id", "info")
    ID_FIELD_NUMBER: _ClassVar[int]
    INFO_FIELD_NUMBER: _ClassVar[int]
    id: str
    info: MapMetaData
    def __init__(self, id: _Optional[str] = ..., info: _Optional[_Union[MapMetaData, _Mapping]] = ...) -> None: ...

class CreateMapResponse(_message.Message):
    __slots__ = ("map", "created")
    MAP_FIELD_NUMBER: _ClassVar[int]
    CREATED_FIELD_NUMBER: _ClassVar[int]
    map: MapSummary
    created: bool
    def __init__(self, map: _Optional[_Union[MapSummary, _Mapping]] = ..., created: _Optional[bool] = ...) -> None: ...

class GetMapRequest(_message.Message):
    __slots__ = ("id",)
    ID_FIELD_NUMBER: _ClassVar[int]
    id: str
    def __init__(self, id: _Optional[str] = ...) -> None: ...

class ListMapsRequest(_message.Message):
    __slots__ = ("limit", "cursor")
    LIMIT_FIELD_NUMBER: _ClassVar[int]
    CURSOR_FIELD_NUMBER: _ClassVar[int]
    limit: int
    cursor: str
    def __init__(self, limit: _Optional[int] = ..., cursor: _Optional[str] = ...) -> None: ...

class ListMapsResponse(_message.Message):
    __slots__ = ("maps", "next")
    MAPS_FIELD_NUMBER: _ClassVar[int]
    NEXT_FIELD_NUMBER: _ClassVar[int]
    maps: _containers.RepeatedCompositeFieldContainer[MapSummary]
    next: str
    def __init__(self, maps: _Optional[_Iterable[_Union[MapSummary, _Mapping]]] = ..., next: _Optional[str] = ...) -> None: ...

class PathRequest(_message.Message):
    __slots__ = ("map", "start", "goal", "algorithm", "robot_radius", "unknown", "occupied_threshold")
    MAP_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    ALGORITHM_FIELD_NUMBER: _ClassVar[int]
    ROBOT_RADIUS_FIELD_NUMBER: _ClassVar[int]
    UNKNOWN_FIELD_NUMBER: _ClassVar[int]
    OCCUPIED_THRESHOLD_FIELD_NUMBER: _ClassVar[int]
    map: str
    start: Point
    goal: Point
    algorithm: str
    robot_radius: float
    unknown: UnknownCells
    occupied_threshold: int
    def __init__(self, map: _Optional[str] = ..., start: _Optional[_Union[Point, _Mapping]] = ..., goal: _Optional[_Union[Point, _Mapping]] = ..., algorithm: _Optional[str] = ..., robot_radius: _Optional[float] = ..., unknown: _Optional[_Union[UnknownCells, str]] = ..., occupied_threshold: _Optional[int] = ...) -> None: ...

class PathResponse(_message.Message):
    __slots__ = ("path", "length", "grid_length", "expanded", "micros")
    PATH_FIELD_NUMBER: _ClassVar[int]
    LENGTH_FIELD_NUMBER: _ClassVar[int]
    GRID_LENGTH_FIELD_NUMBER: _ClassVar[int]
    EXPANDED_FIELD_NUMBER: _ClassVar[int]
    MICROS_FIELD_NUMBER: _ClassVar[int]
    path: _containers.RepeatedCompositeFieldContainer[Point]
    length: float
    grid_length: float
    expanded: int
    micros: int
    def __init__(self, path: _Optional[_Iterable[_Union[Point, _Mapping]]] = ..., length: _Optional[float] = ..., grid_length: _Optional[float] = ..., expanded: _Optional[int] = ..., micros: _Optional[int] = ...) -> None: ...

class SessionOpen(_message.Message):
    __slots__ = ("map", "start", "goal", "robot_radius", "unknown", "occupied_threshold")
    MAP_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    ROBOT_RADIUS_FIELD_NUMBER: _ClassVar[int]
    UNKNOWN_FIELD_NUMBER: _ClassVar[int]
    OCCUPIED_THRESHOLD_FIELD_NUMBER: _ClassVar[int]
    map: str
    start: Point
    goal: Point
    robot_radius: float
    unknown: UnknownCells
    occupied_threshold: int
    def __init__(self, map: _Optional[str] = ..., start: _Optional[_Union[Point, _Mapping]] = ..., goal: _Optional[_Union[Point, _Mapping]] = ..., robot_radius: _Optional[float] = ..., unknown: _Optional[_Union[UnknownCells, str]] = ..., occupied_threshold: _Optional[int] = ...) -> None: ...

class CellChange(_message.Message):
    __slots__ = ("x", "y", "value")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    VALUE_FIELD_NUMBER: _ClassVar[int]
    x: int
    y: int
    value: int
    def __init__(self, x: _Optional[int] = ..., y: _Optional[int] = ..., value: _Optional[int] = ...) -> None: ...

class MapUpdate(_message.Message):
    __slots__ = ("cells",)
    CELLS_FIELD_NUMBER: _ClassVar[int]
    cells: _containers.RepeatedCompositeFieldContainer[CellChange]
    def __init__(self, cells: _Optional[_Iterable[_Union[CellChange, _Mapping]]] = ...) -> None: ...

class SessionRequest(_message.Message):
    __slots__ = ("open", "pose", "update", "answered")
    OPEN_FIELD_NUMBER: _ClassVar[int]
    POSE_FIELD_NUMBER: _ClassVar[int]
    UPDATE_FIELD_NUMBER: _ClassVar[int]
    ANSWERED_FIELD_NUMBER: _ClassVar[int]
    open: SessionOpen
    pose: Point
    update: MapUpdate
    answered: int
    def __init__(self, open: _Optional[_Union[SessionOpen, _Mapping]] = ..., pose: _Optional[_Union[Point, _Mapping]] = ..., update: _Optional[_Union[MapUpdate, _Mapping]] = ..., answered: _Optional[int] = ...) -> None: ...

class SessionResponse(_message.Message):
    __slots__ = ("sequence", "path", "error", "changed_cells")
    SEQUENCE_FIELD_NUMBER: _ClassVar[int]
    PATH_FIELD_NUMBER: _ClassVar[int]
    ERROR_FIELD_NUMBER: _ClassVar[int]
    CHANGED_CELLS_FIELD_NUMBER: _ClassVar[int]
    sequence: int
    path: PathResponse
    error: str
    changed_cells: int
    def __init__(self, sequence: _Optional[int] = ..., path: _Optional[_Union[PathResponse, _Mapping]] = ..., error: _Optional[str] = ..., changed_cells: _Optional[int] = ...) -> None: ...

class Pose2D(_message.Message):
    __slots__ = ("x", "y", "theta")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    THETA_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    theta: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ..., theta: _Optional[float] = ...) -> None: ...

class Twist2D(_message.Message):
    __slots__ = ("linear", "angular")
    LINEAR_FIELD_NUMBER: _ClassVar[int]
    ANGULAR_FIELD_NUMBER: _ClassVar[int]
    linear: float
    angular: float
    def __init__(self, linear: _Optional[float] = ..., angular: _Optional[float] = ...) -> None: ...

class LaserScan(_message.Message):
    __slots__ = ("angle_min", "angle_increment", "range_min", "range_max", "ranges", "sensor", "taken_at")
    ANGLE_MIN_FIELD_NUMBER: _ClassVar[int]
    ANGLE_INCREMENT_FIELD_NUMBER: _ClassVar[int]
    RANGE_MIN_FIELD_NUMBER: _ClassVar[int]
    RANGE_MAX_FIELD_NUMBER: _ClassVar[int]
    RANGES_FIELD_NUMBER: _ClassVar[int]
    SENSOR_FIELD_NUMBER: _ClassVar[int]
    TAKEN_AT_FIELD_NUMBER: _ClassVar[int]
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: _containers.RepeatedScalarFieldContainer[float]
    sensor: Pose2D
    taken_at: Pose2D
    def __init__(self, angle_min: _Optional[float] = ..., angle_increment: _Optional[float] = ..., range_min: _Optional[float] = ..., range_max: _Optional[float] = ..., ranges: _Optional[_Iterable[float]] = ..., sensor: _Optional[_Union[Pose2D, _Mapping]] = ..., taken_at: _Optional[_Union[Pose2D, _Mapping]] = ...) -> None: ...

class DriveOpen(_message.Message):
    __slots__ = ("robot", "params", "planner", "goal", "goal_tolerance", "bounds", "world_id", "seed", "run_world", "run_index")
    ROBOT_FIELD_NUMBER: _ClassVar[int]
    PARAMS_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    GOAL_TOLERANCE_FIELD_NUMBER: _ClassVar[int]
    BOUNDS_FIELD_NUMBER: _ClassVar[int]
    WORLD_ID_FIELD_NUMBER: _ClassVar[int]
    SEED_FIELD_NUMBER: _ClassVar[int]
    RUN_WORLD_FIELD_NUMBER: _ClassVar[int]
    RUN_INDEX_FIELD_NUMBER: _ClassVar[int]
    robot: Robot
    params: Params
    planner: str
    goal: Point
    goal_tolerance: float
    bounds: Bounds
    world_id: str
    seed: int
    run_world: str
    run_index: int
    def __init__(self, robot: _Optional[_Union[Robot, str]] = ..., params: _Optional[_Union[Params, _Mapping]] = ..., planner: _Optional[str] = ..., goal: _Optional[_Union[Point, _Mapping]] = ..., goal_tolerance: _Optional[float] = ..., bounds: _Optional[_Union[Bounds, _Mapping]] = ..., world_id: _Optional[str] = ..., seed: _Optional[int] = ..., run_world: _Optional[str] = ..., run_index: _Optional[int] = ...) -> None: ...

class Observation(_message.Message):
    __slots__ = ("t", "pose", "velocity", "scans")
    T_FIELD_NUMBER: _ClassVar[int]
    POSE_FIELD_NUMBER: _ClassVar[int]
    VELOCITY_FIELD_NUMBER: _ClassVar[int]
    SCANS_FIELD_NUMBER: _ClassVar[int]
    t: float
    pose: Pose2D
    velocity: Twist2D
    scans: _containers.RepeatedCompositeFieldContainer[LaserScan]
    def __init__(self, t: _Optional[float] = ..., pose: _Optional[_Union[Pose2D, _Mapping]] = ..., velocity: _Optional[_Union[Twist2D, _Mapping]] = ..., scans: _Optional[_Iterable[_Union[LaserScan, _Mapping]]] = ...) -> None: ...

class DriveRequest(_message.Message):
    __slots__ = ("open", "observation", "answered")
    OPEN_FIELD_NUMBER: _ClassVar[int]
    OBSERVATION_FIELD_NUMBER: _ClassVar[int]
    ANSWERED_FIELD_NUMBER: _ClassVar[int]
    open: DriveOpen
    observation: Observation
    answered: int
    def __init__(self, open: _Optional[_Union[DriveOpen, _Mapping]] = ..., observation: _Optional[_Union[Observation, _Mapping]] = ..., answered: _Optional[int] = ...) -> None: ...

class DriveCommand(_message.Message):
    __slots__ = ("velocity", "state", "hold", "again", "failure", "reason", "waypoint", "new_waypoint", "stats")
    VELOCITY_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELD_NUMBER: _ClassVar[int]
    HOLD_FIELD_NUMBER: _ClassVar[int]
    AGAIN_FIELD_NUMBER: _ClassVar[int]
    FAILURE_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    WAYPOINT_FIELD_NUMBER: _ClassVar[int]
    NEW_WAYPOINT_FIELD_NUMBER: _ClassVar[int]
    STATS_FIELD_NUMBER: _ClassVar[int]
    velocity: Twist2D
    state: DriveState
    hold: bool
    again: bool
    failure: DriveFailure
    reason: str
    waypoint: Point
    new_waypoint: bool
    stats: RunStats
    def __init__(self, velocity: _Optional[_Union[Twist2D, _Mapping]] = ..., state: _Optional[_Union[DriveState, str]] = ..., hold: _Optional[bool] = ..., again: _Optional[bool] = ..., failure: _Optional[_Union[DriveFailure, str]] = ..., reason: _Optional[str] = ..., waypoint: _Optional[_Union[Point, _Mapping]] = ..., new_waypoint: _Optional[bool] = ..., stats: _Optional[_Union[RunStats, _Mapping]] = ...) -> None: ...

class DriveOpened(_message.Message):
    __slots__ = ("params", "steers", "goal")
    PARAMS_FIELD_NUMBER: _ClassVar[int]
    STEERS_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    params: Params
    steers: bool
    goal: Point
    def __init__(self, params: _Optional[_Union[Params, _Mapping]] = ..., steers: _Optional[bool] = ..., goal: _Optional[_Union[Point, _Mapping]] = ...) -> None: ...

class DriveResponse(_message.Message):
    __slots__ = ("sequence", "opened", "command")
    SEQUENCE_FIELD_NUMBER: _ClassVar[int]
    OPENED_FIELD_NUMBER: _ClassVar[int]
    COMMAND_FIELD_NUMBER: _ClassVar[int]
    sequence: int
    opened: DriveOpened
    command: DriveCommand
    def __init__(self, sequence: _Optional[int] = ..., opened: _Optional[_Union[DriveOpened, _Mapping]] = ..., command: _Optional[_Union[DriveCommand, _Mapping]] = ...) -> None: ...

class SimulateOpen(_message.Message):
    __slots__ = ("world_id", "robot", "params", "seed", "run_index", "planner", "experiment_id", "waypoints")
    WORLD_ID_FIELD_NUMBER: _ClassVar[int]
    ROBOT_FIELD_NUMBER: _ClassVar[int]
    PARAMS_FIELD_NUMBER: _ClassVar[int]
    SEED_FIELD_NUMBER: _ClassVar[int]
    RUN_INDEX_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    EXPERIMENT_ID_FIELD_NUMBER: _ClassVar[int]
    WAYPOINTS_FIELD_NUMBER: _ClassVar[int]
    world_id: str
    robot: Robot
    params: Params
    seed: int
    run_index: int
    planner: str
    experiment_id: str
    waypoints: bool
    def __init__(self, world_id: _Optional[str] = ..., robot: _Optional[_Union[Robot, str]] = ..., params: _Optional[_Union[Params, _Mapping]] = ..., seed: _Optional[int] = ..., run_index: _Optional[int] = ..., planner: _Optional[str] = ..., experiment_id: _Optional[str] = ..., waypoints: _Optional[bool] = ...) -> None: ...

class SimulateOpened(_message.Message):
    __slots__ = ("params", "goal", "start", "bounds", "world", "seed", "observation", "run_index")
    PARAMS_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    BOUNDS_FIELD_NUMBER: _ClassVar[int]
    WORLD_FIELD_NUMBER: _ClassVar[int]
    SEED_FIELD_NUMBER: _ClassVar[int]
    OBSERVATION_FIELD_NUMBER: _ClassVar[int]
    RUN_INDEX_FIELD_NUMBER: _ClassVar[int]
    params: Params
    goal: Point
    start: Point
    bounds: Bounds
    world: str
    seed: int
    observation: Observation
    run_index: int
    def __init__(self, params: _Optional[_Union[Params, _Mapping]] = ..., goal: _Optional[_Union[Point, _Mapping]] = ..., start: _Optional[_Union[Point, _Mapping]] = ..., bounds: _Optional[_Union[Bounds, _Mapping]] = ..., world: _Optional[str] = ..., seed: _Optional[int] = ..., observation: _Optional[_Union[Observation, _Mapping]] = ..., run_index: _Optional[int] = ...) -> None: ...

class SimulateEnd(_message.Message):
    __slots__ = ("run", "experiment_id")
    RUN_FIELD_NUMBER: _ClassVar[int]
    EXPERIMENT_ID_FIELD_NUMBER: _ClassVar[int]
    run: Run
    experiment_id: str
    def __init__(self, run: _Optional[_Union[Run, _Mapping]] = ..., experiment_id: _Optional[str] = ...) -> None: ...

class SimulateRequest(_message.Message):
    __slots__ = ("open", "command", "answered")
    OPEN_FIELD_NUMBER: _ClassVar[int]
    COMMAND_FIELD_NUMBER: _ClassVar[int]
    ANSWERED_FIELD_NUMBER: _ClassVar[int]
    open: SimulateOpen
    command: DriveCommand
    answered: int
    def __init__(self, open: _Optional[_Union[SimulateOpen, _Mapping]] = ..., command: _Optional[_Union[DriveCommand, _Mapping]] = ..., answered: _Optional[int] = ...) -> None: ...

class SimulateResponse(_message.Message):
    __slots__ = ("sequence", "opened", "observation", "end")
    SEQUENCE_FIELD_NUMBER: _ClassVar[int]
    OPENED_FIELD_NUMBER: _ClassVar[int]
    OBSERVATION_FIELD_NUMBER: _ClassVar[int]
    END_FIELD_NUMBER: _ClassVar[int]
    sequence: int
    opened: SimulateOpened
    observation: Observation
    end: SimulateEnd
    def __init__(self, sequence: _Optional[int] = ..., opened: _Optional[_Union[SimulateOpened, _Mapping]] = ..., observation: _Optional[_Union[Observation, _Mapping]] = ..., end: _Optional[_Union[SimulateEnd, _Mapping]] = ...) -> None: ...

class SimulateBatchRequest(_message.Message):
    __slots__ = ("lanes", "answered")
    LANES_FIELD_NUMBER: _ClassVar[int]
    ANSWERED_FIELD_NUMBER: _ClassVar[int]
    lanes: _containers.RepeatedCompositeFieldContainer[SimulateLaneRequest]
    answered: int
    def __init__(self, lanes: _Optional[_Iterable[_Union[SimulateLaneRequest, _Mapping]]] = ..., answered: _Optional[int] = ...) -> None: ...

class SimulateLaneRequest(_message.Message):
    __slots__ = ("lane", "open", "command")
    LANE_FIELD_NUMBER: _ClassVar[int]
    OPEN_FIELD_NUMBER: _ClassVar[int]
    COMMAND_FIELD_NUMBER: _ClassVar[int]
    lane: int
    open: SimulateOpen
    command: DriveCommand
    def __init__(self, lane: _Optional[int] = ..., open: _Optional[_Union[SimulateOpen, _Mapping]] = ..., command: _Optional[_Union[DriveCommand, _Mapping]] = ...) -> None: ...

class SimulateBatchResponse(_message.Message):
    __slots__ = ("sequence", "lanes")
    SEQUENCE_FIELD_NUMBER: _ClassVar[int]
    LANES_FIELD_NUMBER: _ClassVar[int]
    sequence: int
    lanes: _containers.RepeatedCompositeFieldContainer[SimulateLaneResponse]
    def __init__(self, sequence: _Optional[int] = ..., lanes: _Optional[_Iterable[_Union[SimulateLaneResponse, _Mapping]]] = ...) -> None: ...

class SimulateLaneResponse(_message.Message):
    __slots__ = ("lane", "opened", "observation", "end", "opened_end")
    LANE_FIELD_NUMBER: _ClassVar[int]
    OPENED_FIELD_NUMBER: _ClassVar[int]
    OBSERVATION_FIELD_NUMBER: _ClassVar[int]
    END_FIELD_NUMBER: _ClassVar[int]
    OPENED_END_FIELD_NUMBER: _ClassVar[int]
    lane: int
    opened: SimulateOpened
    observation: Observation
    end: SimulateEnd
    opened_end: SimulateEnd
    def __init__(self, lane: _Optional[int] = ..., opened: _Optional[_Union[SimulateOpened, _Mapping]] = ..., observation: _Optional[_Union[Observation, _Mapping]] = ..., end: _Optional[_Union[SimulateEnd, _Mapping]] = ..., opened_end: _Optional[_Union[SimulateEnd, _Mapping]] = ...) -> None: ...
