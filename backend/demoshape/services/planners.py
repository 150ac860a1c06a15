"""The protocol's planners: solved or checked once at study creation, loaded from disk after.

Exact policies live in ``<data_dir>/cache/exact-<problem key>-<objective>.npz``, PPO models
in ``<data_dir>/models`` (a protocol naming a file anywhere else is refused). A request
never solves anything: :meth:`PlannerCache.get` only loads a file and checks its checksum.
A study over two features whose policy is more than a request may solve is solved in the
background (:mod:`demoshape.services.planner_solves`), its creation refused until it is done.
"""

from __future__ import annotations

import hashlib
import importlib
import math
import threading
from pathlib import Path

from demoshape.planning import cache
from demoshape.planning.adaptive import AdaptivePlanner, aim_grid
from demoshape.planning.base import Planner
from demoshape.planning.exact import ExactPlanner, Objective, SolvedPolicy, solve
from demoshape.services.planner_solves import RETRY_AFTER_S, BackgroundSolves
from demoshape.study.errors import InvalidInputError, PlannerSolvingError, PlannerUnavailableError
from demoshape.study.protocol import PlannerSpec, Protocol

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


def prepare(
    protocol: Protocol, data_dir: Path, background: BackgroundSolves | None = None
) -> Protocol:
    """Make the protocol's planner available on disk; return the protocol with its checksum.

    Exact: solve the policy unless a valid cached file exists; over a grid, one beyond the
    request's budget is left to ``background`` when given (:class:`PlannerSolvingError` until
    it is on disk), solved here otherwise (start-up, commands). PPO: the model file must be in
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
        checksum = _exact_checksum(protocol, data_dir, background)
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


def _exact_checksum(protocol: Protocol, data_dir: Path, background: BackgroundSolves | None) -> str:
    """The checksum of the protocol's exact policy, cached or solved (see :func:`prepare`)."""
    problem = protocol.problem()
    work = math.comb(problem.horizon + problem.n_bins, problem.n_bins) * problem.n_bins
    if work > (MAX_EXACT_WORK if problem.grid is None else MAX_GRID_WORK):
        raise InvalidInputError(
            "protocol.demonstrations_per_block",
            "too many intervals and demonstrations for the exact planner; use a PPO model",
        )
    path = policy_path(data_dir, protocol)
    cached = _cached_policy_checksum(path, protocol)
    if cached is not None:
        return cached
    objective = Objective(protocol.planner.objective)
    if work > MAX_EXACT_WORK and background is not None:
        state = background.start(problem, objective, path)
        raise PlannerSolvingError(
            f"the exact policy over the {problem.n_bins} cells is {state} off the request "
            f"path; try again in {RETRY_AFTER_S} s",
            RETRY_AFTER_S,
        )
    return solve(problem, objective).save(path)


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


def _cached_policy_checksum(path: Path, protocol: Protocol) -> str | None:
    if not path.is_file():
        return None
    try:
        policy = SolvedPolicy.load(path)
    except ValueError:
        return None
    if policy.problem != protocol.problem() or policy.objective.value != protocol.planner.objective:
        return None
    return policy.checksum()


class PlannerCache:
    """Planners loaded from disk, one per planner checksum, shared across requests."""

    def __init__(self, data_dir: Path) -> None:
        self.data_dir = data_dir
        self.background = BackgroundSolves()
        self._planners: dict[str, Planner] = {}
        self._lock = threading.Lock()

    def get(self, protocol: Protocol) -> Planner:
        """The active condition's planner of ``protocol`` (loaded on first use)."""
        spec: PlannerSpec = protocol.planner
        if spec.checksum is None:
            raise PlannerUnavailableError("the protocol's planner was never prepared")
        with self._lock:
            planner = self._planners.get(spec.checksum)
            if planner is None:
                planner = self._load(protocol, spec.checksum)
                self._planners[spec.checksum] = planner
            return planner

    def _load(self, protocol: Protocol, checksum: str) -> Planner:
        if protocol.planner.kind == "adaptive":
            adaptive = adaptive_planner(protocol)
            if adaptive.checksum != checksum:
                raise PlannerUnavailableError("the adaptive planner differs from the protocol's")
            return adaptive
        if protocol.planner.kind == "exact":
            path = policy_path(self.data_dir, protocol)
            try:
                exact = ExactPlanner.from_file(path)
            except (OSError, ValueError) as exc:
                raise PlannerUnavailableError(f"the exact policy {path} is unusable") from exc
            if exact.checksum != checksum:
                raise PlannerUnavailableError(f"{path} is not the protocol's policy")
            return exact
        model = model_file(self.data_dir, protocol)
        if not _contained(self.data_dir, model):
            raise PlannerUnavailableError("the PPO model is outside DEMOSHAPE_DATA_DIR/models")
        if not model.is_file() or file_sha256(model) != checksum:
            raise PlannerUnavailableError(f"the PPO model file {model} is missing or changed")
        return load_ppo(model)
