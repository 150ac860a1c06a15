"""The protocol's planners: solved or checked once at study creation, loaded from disk after.

Exact policies live in ``<data_dir>/cache/exact-<problem key>-<objective>.npz``, PPO models
in ``<data_dir>/models`` (a protocol naming a file anywhere else is refused). A request
never solves anything: :meth:`PlannerCache.get` only loads a file and checks its checksum.
A study over two features whose policy is more than a request may solve is stored before its
policy is solved (:func:`background_solve`, :mod:`demoshape.services.planner_solves`): its
protocol then carries no planner checksum, its policy's row in ``planner_solves`` does once
solved, and :meth:`PlannerCache.get` says the planner is not ready until the file is there.
"""

from __future__ import annotations

import hashlib
import importlib
import math
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from demoshape.planning import cache
from demoshape.planning.adaptive import AdaptivePlanner, aim_grid
from demoshape.planning.base import Planner
from demoshape.planning.cache import valid_policy
from demoshape.planning.exact import ExactPlanner, Objective, solve
from demoshape.study.errors import (
    InvalidInputError,
    PlannerNotReadyError,
    PlannerUnavailableError,
)
from demoshape.study.planner_state import READY, PlannerStatus
from demoshape.study.protocol import Protocol
from demoshape.study.protocol_parts import PlannerSpec

# The exact solver visits every count vector, C(T + N, N) of them, each with its N successors.
# Creating a study solves it in the request: up to this much work (vectors times intervals) it
# takes well under the 2 s a request may take, even on a loaded machine (docs/benchmarks.md,
# API refusals). The paper's N = 6, T = 12 is 111,384.
MAX_EXACT_WORK = 3_000_000
# Over a grid, a policy beyond the request's budget is solved in the background, up to this
# much work: the 3 x 3 grid with T = 18 is 42 million (4.7 million count vectors, about 4 s).
MAX_GRID_WORK = 50_000_000


def policy_path(data_dir: Path, protocol: Protocol) -> Path:
    """Where the exact policy of ``protocol`` is cached (shared with the command line's cache)."""
    return cache.policy_path(data_dir / "cache", protocol.problem(), protocol.planner.objective)


@dataclass(frozen=True)
class BackgroundSolve:
    """An exact policy to solve off the request path: its name (its file's, without the
    suffix), its problem as :meth:`CollectionProblem.describe` gives it, and its objective."""

    policy: str
    problem: dict[str, Any]
    objective: str


def background_solve(protocol: Protocol, data_dir: Path) -> BackgroundSolve | None:
    """The solve a study of ``protocol`` waits for, or None when its planner can be made
    ready in a request (:func:`prepare`): an exact policy over a grid, more work than a
    request may do and not on disk yet. Raises :class:`InvalidInputError` for a problem too
    large for the exact planner."""
    if protocol.planner.kind != "exact":
        return None
    problem = protocol.problem()
    if _exact_work(protocol) <= MAX_EXACT_WORK:
        return None
    path = policy_path(data_dir, protocol)
    if valid_policy(path, problem, protocol.planner.objective) is not None:
        return None
    return BackgroundSolve(path.stem, problem.describe(), protocol.planner.objective)


def _exact_work(protocol: Protocol) -> int:
    """The exact solver's work (count vectors times intervals), refused beyond its limit."""
    problem = protocol.problem()
    work = math.comb(problem.horizon + problem.n_bins, problem.n_bins) * problem.n_bins
    if work > (MAX_EXACT_WORK if problem.grid is None else MAX_GRID_WORK):
        raise InvalidInputError(
            "protocol.demonstrations_per_block",
            "too many intervals and demonstrations for the exact planner; use a PPO model",
        )
    return work


def planner_file(data_dir: Path, protocol: Protocol) -> Path | None:
    """The file the protocol's planner is loaded from (``None``: the adaptive one needs none)."""
    spec = protocol.planner
    if spec.kind == "adaptive":
        return None
    if spec.kind == "exact":
        return policy_path(data_dir, protocol)
    return model_file(data_dir, protocol)


def models_dir(data_dir: Path) -> Path:
    """The folder PPO model files are loaded from: ``<data_dir>/models``."""
    return Path(data_dir) / "models"


def model_file(data_dir: Path, protocol: Protocol) -> Path:
    """The PPO model file of ``protocol`` (relative paths are under :func:`models_dir`),
    with its symbolic links followed; it may lie outside the folder (see :func:`_contained`)."""
    return (models_dir(data_dir) / str(protocol.planner.model_path)).resolve()


def _contained(data_dir: Path, model: Path) -> bool:
    # A protocol comes from a client: it may name only files the operator put in the folder.
    return model.is_relative_to(models_dir(data_dir).resolve())


def file_sha256(path: Path) -> str:
    """sha256 of a file's bytes."""
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def prepare(protocol: Protocol, data_dir: Path) -> Protocol:
    """Make the protocol's planner available on disk; return the protocol with its checksum.

    Exact: solve the policy unless a valid cached file exists (the server leaves one beyond a
    request's budget to :func:`background_solve` instead). PPO: the model file must be in
    ``<data_dir>/models``, load and be trained for the protocol's problem; its sha256 is
    recorded. Adaptive: nothing to
    prepare; its checksum names its problem and aim grid. Raises
    :class:`InvalidInputError` for an unusable model or an exact problem too large to solve,
    also when the planner differs from the checksum the protocol gives (the client's error).
    """
    spec = protocol.planner
    if spec.kind == "adaptive":
        checksum = adaptive_planner(protocol).checksum
    elif spec.kind == "exact":
        checksum = _exact_checksum(protocol, data_dir)
    else:
        model = model_file(data_dir, protocol)
        field = "protocol.planner.model_path"
        if not _contained(data_dir, model):
            # The same answer whether or not the file exists: no probing of the server's disk.
            raise InvalidInputError(
                field, "the PPO model must be a file in DEMOSHAPE_DATA_DIR/models"
            )
        if not model.is_file():
            raise InvalidInputError(field, f"the PPO model file {model} does not exist")
        checksum = file_sha256(model)
        try:
            planner = load_ppo(model)
        except PlannerUnavailableError as exc:
            raise InvalidInputError(field, str(exc)) from exc
        _check_ppo_problem(planner, protocol)
    if spec.checksum is not None and spec.checksum != checksum:
        raise InvalidInputError(
            "protocol.planner.checksum", "the planner does not match the protocol's checksum"
        )
    return protocol.model_copy(update={"planner": spec.model_copy(update={"checksum": checksum})})


def _exact_checksum(protocol: Protocol, data_dir: Path) -> str:
    """The checksum of the protocol's exact policy, cached or solved (see :func:`prepare`)."""
    _exact_work(protocol)
    path = policy_path(data_dir, protocol)
    cached = valid_policy(path, protocol.problem(), protocol.planner.objective)
    if cached is not None:
        return cached.checksum()
    return solve(protocol.problem(), Objective(protocol.planner.objective)).save(path)


def adaptive_planner(protocol: Protocol) -> AdaptivePlanner:
    """The adaptive planner of ``protocol``, aiming where the robot can stand for every task.

    The aim is the robot-to-target distance in interval units; the robot's travel limits
    bound it, and a margin of one interval beyond the valid range is all it ever needs.
    """
    geometry, feature = protocol.geometry, protocol.feature
    low, high = -1.0, protocol.binning().n_bins + 1.0
    for task in protocol.tasks:
        area = geometry.target_area_x(task.direction)
        reach = sorted(
            task.direction * (area - base) for base in (geometry.travel_min, geometry.travel_max)
        )
        low = max(low, (reach[0] - feature.low) / feature.interval)
        high = min(high, (reach[1] - feature.low) / feature.interval)
    if high < low:
        raise InvalidInputError(
            "protocol.geometry", "the robot cannot reach any aim point for every task"
        )
    # Every throw is measured in a study, valid or not: the likelihood is not truncated.
    return AdaptivePlanner(
        protocol.problem(),
        aim_grid(protocol.binning().n_bins, low, high),
        truncated=False,
        objective=protocol.planner.objective,
    )


def load_ppo(model: Path) -> Planner:
    """Load a PPO model file with ``demoshape.planning.ppo`` (imported only when needed)."""
    try:
        ppo = importlib.import_module("demoshape.planning.ppo")
        planner: Planner = ppo.PPOPlanner.from_file(model)
    except Exception as exc:  # any failure to load means the file is not a usable model
        raise PlannerUnavailableError(f"{model} is not a usable PPO model: {exc}") from exc
    return planner


def _check_ppo_problem(planner: Planner, protocol: Protocol) -> None:
    trained_for = getattr(planner, "problem", None)
    if trained_for is not None and trained_for != protocol.problem():
        raise InvalidInputError(
            "protocol.planner.model_path", "the PPO model was trained for another problem"
        )


class PlannerCache:
    """Planners loaded from disk, one per planner checksum (an exact policy solved off the
    request path: one per policy file), shared across requests; ``status`` reads the row of
    a policy being solved (None: it has none; by default no policy has one)."""

    def __init__(
        self, data_dir: Path, status: Callable[[str], PlannerStatus | None] = lambda _: None
    ) -> None:
        self.data_dir = data_dir
        self._status = status
        self._planners: dict[str, Planner] = {}
        self._policies: dict[str, str] = {}
        self._lock = threading.Lock()

    def get(self, protocol: Protocol) -> Planner:
        """The active condition's planner of ``protocol`` (loaded on first use);
        :class:`PlannerNotReadyError` while its policy is solved off the request path or when
        that solve failed, :class:`PlannerUnavailableError` when its file is missing."""
        spec: PlannerSpec = protocol.planner
        if spec.checksum is None and spec.kind != "exact":
            raise PlannerUnavailableError("the protocol's planner was never prepared")
        key = spec.checksum or f"policy:{self.policy_name(protocol)}"
        with self._lock:
            planner = self._planners.get(key)
            if planner is None:
                planner = self._load(protocol, spec.checksum)
                self._planners[key] = planner
            return planner

    def policy_name(self, protocol: Protocol) -> str:
        """The name of the exact policy file of ``protocol`` (worked out once per protocol)."""
        checksum = protocol.checksum()
        name = self._policies.get(checksum)
        if name is None:
            name = self._policies[checksum] = policy_path(self.data_dir, protocol).stem
        return name

    def status(self, protocol: Protocol, rows: Mapping[str, PlannerStatus]) -> PlannerStatus:
        """The state of the protocol's planner, given the policies' rows by name: an exact
        policy with a row says what the row says, any other planner is ready."""
        if protocol.planner.kind != "exact":
            return READY
        return rows.get(self.policy_name(protocol), READY)

    def _load(self, protocol: Protocol, checksum: str | None) -> Planner:
        if protocol.planner.kind == "adaptive":
            adaptive = adaptive_planner(protocol)
            if adaptive.checksum != checksum:
                raise PlannerUnavailableError("the adaptive planner differs from the protocol's")
            return adaptive
        if protocol.planner.kind == "exact":
            return self._load_exact(protocol, checksum)
        model = model_file(self.data_dir, protocol)
        if not _contained(self.data_dir, model):
            raise PlannerUnavailableError("the PPO model is outside DEMOSHAPE_DATA_DIR/models")
        if not model.is_file() or file_sha256(model) != checksum:
            raise PlannerUnavailableError(f"the PPO model file {model} is missing or changed")
        return load_ppo(model)

    def _load_exact(self, protocol: Protocol, checksum: str | None) -> Planner:
        """The exact policy's file, checked against the protocol's checksum (none: the
        policy was solved off the request path, its file checks itself and its problem)."""
        path = policy_path(self.data_dir, protocol)
        policy = valid_policy(path, protocol.problem(), protocol.planner.objective)
        if policy is None:
            status = self._status(path.stem)
            if status is not None and status.state != "ready":
                raise PlannerNotReadyError(status)
            raise PlannerUnavailableError(f"the exact policy {path} is missing or unusable")
        exact = ExactPlanner(policy)
        if checksum is not None and exact.checksum != checksum:
            raise PlannerUnavailableError(f"{path} is not the protocol's policy")
        return exact
