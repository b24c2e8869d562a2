"""pathlab from Python: the service's APIs (`Client`), its simulator for a
planner of your own (`Episode`, over the `pathlab.v1.Simulate` stream; `Episodes`,
many in lanes of one stream), and
Gymnasium environments (`pathlab.gym`: `pathlab/Barn-v0`, `pathlab/Room-v0`,
registered on import).

The service is found at PATHLAB_GRPC / PATHLAB_URL (token: PATHLAB_TOKEN);
with neither set, a `pathlab serve` is started for the process (`pathlab._service`).
"""

from ._service import Address, Server, ServiceError
from .client import ApiError, Client, Experiment, Progress
from .episode import BARN_RULES, Episode, EpisodeError, Episodes, Lane, beam_angles, ranges

__all__ = [
    "Address",
    "ApiError",
    "BARN_RULES",
    "Client",
    "Episode",
    "EpisodeError",
    "Episodes",
    "Experiment",
    "Lane",
    "Progress",
    "Server",
    "ServiceError",
    "beam_angles",
    "ranges",
]

__version__ = "0.1.0"

from . import gym as gym  # noqa: E402  (registers the environments)
