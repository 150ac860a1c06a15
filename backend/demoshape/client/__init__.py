"""A Python client of the study server's REST API (see :mod:`demoshape.client.api`).

It depends on ``httpx`` alone, so the simulator, the benchmarks and the tests can all use it;
the paths are in :mod:`demoshape.client.paths`.
"""

from demoshape.client.api import ApiClient, ExportFormat, RawApi, bearer, connect
from demoshape.client.bodies import Demonstration, Trajectory
from demoshape.client.errors import ApiError, decoded

__all__ = [
    "ApiClient",
    "ApiError",
    "Demonstration",
    "ExportFormat",
    "RawApi",
    "Trajectory",
    "bearer",
    "connect",
    "decoded",
]
