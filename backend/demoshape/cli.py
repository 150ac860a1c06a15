"""The ``demoshape`` command line: thin wrappers over planning, study and analysis.

Every command validates its arguments up front; a bad argument prints one line to stderr and
exits with code 2. ``--json`` prints machine-readable results on stdout.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer

from demoshape.core import targets
from demoshape.planning.problem import CollectionProblem

app = typer.Typer(
    name="demoshape",
    help="Active demonstration collection: solve, train, simulate and run studies.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.callback()
def _root() -> None:
    """Active demonstration collection: solve, train, simulate and run studies."""


class UsageError(Exception):
    """A bad argument: reported on one line, exit code 2."""


@contextmanager
def _usage_errors() -> Iterator[None]:
    try:
        yield
    except (UsageError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2) from None


def _emit(result: dict[str, Any], as_json: bool, render: Callable[[dict[str, Any]], str]) -> None:
    typer.echo(json.dumps(result, indent=2) if as_json else render(result))


BinsOption = Annotated[int, typer.Option("--bins", help="Number of intervals N.")]
HorizonOption = Annotated[
    int | None,
    typer.Option(
        "--horizon", help="Demonstrations per episode T (default: the counts' sum, else 2N)."
    ),
]
SigmaOption = Annotated[float, typer.Option("--sigma", help="Transition sd sigma_d (eq. 4).")]
TargetOption = Annotated[
    str | None, typer.Option("--target", help="uniform, normal or bimodal (default uniform).")
]
CountsOption = Annotated[
    str | None, typer.Option("--target-counts", help="Comma-separated target counts c1,..,cN.")
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")]


def build_problem(
    bins: int, horizon: int | None, sigma: float, target: str | None, target_counts: str | None
) -> CollectionProblem:
    """The MDP parameters from the shared CLI options (see the module docstring for errors)."""
    if bins < 1:
        raise UsageError("--bins must be at least 1")
    if not sigma > 0:
        raise UsageError("--sigma must be positive")
    if target is not None and target_counts is not None:
        raise UsageError("give either --target or --target-counts, not both")
    if target_counts is not None:
        try:
            values = [float(part) for part in target_counts.split(",")]
        except ValueError:
            raise UsageError("--target-counts must be comma-separated whole numbers") from None
        counts = targets.validated_counts(values, bins)
        if horizon is not None and int(counts.sum()) != horizon:
            raise UsageError(
                f"--target-counts sum to {int(counts.sum())}, but --horizon is {horizon}"
            )
        return CollectionProblem(tuple(int(c) for c in counts), sigma)
    horizon = 2 * bins if horizon is None else horizon
    if horizon < 1:
        raise UsageError("--horizon must be at least 1")
    probabilities = targets.named(target or "uniform", bins)
    counts = targets.largest_remainder(probabilities, horizon)
    return CollectionProblem(tuple(int(c) for c in counts), sigma)


@app.command()
def solve(
    bins: BinsOption = 6,
    horizon: HorizonOption = None,
    sigma: SigmaOption = 0.5,
    target: TargetOption = None,
    target_counts: CountsOption = None,
    objective: Annotated[
        str, typer.Option("--objective", help="deviation (expected e_dev) or paper (eq. 5).")
    ] = "deviation",
    out: Annotated[Path | None, typer.Option("--out", help="Write the policy file here.")] = None,
    as_json: JsonOption = False,
) -> None:
    """Solve the optimal collection policy exactly by backward induction."""
    from demoshape.planning.exact import Objective
    from demoshape.planning.exact import solve as solve_exact

    with _usage_errors():
        if objective not in {o.value for o in Objective}:
            raise UsageError("--objective must be 'deviation' or 'paper'")
        problem = build_problem(bins, horizon, sigma, target, target_counts)
        policy = solve_exact(problem, objective)
    result: dict[str, Any] = {
        "problem": problem.describe(),
        "objective": policy.objective.value,
        "expected_deviation": policy.expected_deviation,
        "expected_return": policy.expected_return,
        "states": policy.states,
        "seconds": policy.seconds,
    }
    if out is not None:
        result["checksum"] = policy.save(out)
        result["file"] = str(out)
    _emit(
        result,
        as_json,
        lambda r: (
            f"solved {r['states']} states in {r['seconds']:.2f} s: expected e_dev "
            f"{r['expected_deviation']:.6f}, expected return {r['expected_return']:.6f}"
            + (f"\npolicy written to {r['file']}" if "file" in r else "")
        ),
    )


def main() -> None:
    """Entry point of the console script."""
    app()


PlotOption = Annotated[
    Path | None, typer.Option("--plot", help="Write the figures to this PNG file.")
]


@app.command()
def simulate(
    planner: Annotated[
        str | None,
        typer.Option(
            "--planner", help="natural, greedy, exact or ppo:FILE (default: the paper table)."
        ),
    ] = None,
    bins: BinsOption = 10,
    horizon: HorizonOption = None,
    sigma: SigmaOption = 0.5,
    target: TargetOption = None,
    target_counts: CountsOption = None,
    trials: Annotated[int, typer.Option("--trials", help="Independent trials.")] = 30,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the pool and the draws.")] = 0,
    teacher_bias_sd: Annotated[
        float, typer.Option("--teacher-bias-sd", help="Teacher bias ~ Normal(0, B^2).")
    ] = 0.0,
    teacher_sigma_range: Annotated[
        str | None,
        typer.Option(
            "--teacher-sigma-range", help="Teacher spread ~ Uniform(LO,HI); default sigma."
        ),
    ] = None,
    as_json: JsonOption = False,
    plot: PlotOption = None,
) -> None:
    """Simulated collection (paper §IV-A): natural vs active e_dev, and the sigma_d sweep."""
    from demoshape.analysis import figures, simulated_collection
    from demoshape.settings import Settings

    cache = Settings().cache_dir
    with _usage_errors():
        if trials < 1:
            raise UsageError("--trials must be at least 1")
        if planner is None:
            if target is not None or target_counts is not None:
                raise UsageError("--target and --target-counts apply with --planner only")
            if bins < 1:
                raise UsageError("--bins must be at least 1")
            if not sigma > 0:
                raise UsageError("--sigma must be positive")
            report, results, sweep = simulated_collection.paper_experiment(
                seed,
                trials,
                cache,
                n_bins=bins,
                horizon=2 * bins if horizon is None else horizon,
                sigma=sigma,
            )
        else:
            problem = build_problem(bins, horizon, sigma, target, target_counts)
            teachers = simulated_collection.TeacherPopulation(
                teacher_bias_sd, *_spread_range(teacher_sigma_range, sigma)
            )
            report, trials_run = simulated_collection.run_planner(
                planner, problem, trials, seed, cache, teachers
            )
    if plot is not None:
        if planner is None:
            figures.paper_figures(results, sweep, plot)
        else:
            figures.planner_figure(planner, problem, trials_run, plot)
        report["plot"] = str(plot)
    _emit(report, as_json, _render_simulation)


def _spread_range(text: str | None, sigma: float) -> tuple[float, float]:
    if text is None:
        return sigma, sigma
    try:
        low, high = (float(part) for part in text.split(","))
    except ValueError:
        raise UsageError("--teacher-sigma-range must be two numbers LO,HI") from None
    return low, high


def _render_simulation(report: dict[str, Any]) -> str:
    if "planner" in report:
        return (
            f"{report['planner']}: e_dev {report['deviation_mean']:.4f} "
            f"(SD {report['deviation_sd']:.4f}) over {report['trials']} trials"
        )
    lines = [
        f"Simulated collection, N={report['bins']}, T={report['horizon']}, "
        f"sigma_d={report['sigma']}, {report['trials']} trials, seed {report['seed']}",
        "",
        f"{'target':<9} {'natural M (SD)':<17} {'active M (SD)':<17} {'t':>7} {'df':>4} "
        f"{'p':>9} {'d':>6}  {'exact E':>7}   paper natural / active",
    ]
    for kind, row in report["targets"].items():
        nat, act, test = row["natural"], row["active"], row["test"]
        t, p, d = (
            test[key] if test[key] is not None else float("nan") for key in ("t", "p", "cohens_d")
        )
        lines.append(
            f"{kind:<9} {nat['mean']:.4f} ({nat['sd']:.4f})  {act['mean']:.4f} ({act['sd']:.4f})  "
            f"{t:7.2f} {test['df']:4.0f} {p:9.2e} {d:6.2f}  {row['active_expected']:7.4f}   "
            f"{row['paper']['natural_mean']:.4f} / {row['paper']['active_mean']:.4f}"
        )
    lines += [
        "",
        "exact E: the exact policy's expected e_dev (eq. 6), of which the trials' mean is a sample",
        "",
        "Sensitivity: active e_dev M (SD) [exact E] by sigma_d",
    ]
    sigmas = [entry["sigma"] for entry in next(iter(report["sensitivity"].values()))]
    lines.append(f"{'target':<9} " + " ".join(f"{s:>24}" for s in sigmas))
    for kind, entries in report["sensitivity"].items():
        cells = (f"{e['mean']:.4f} ({e['sd']:.4f}) [{e['expected']:.4f}]" for e in entries)
        lines.append(f"{kind:<9} " + " ".join(cells))
    if "plot" in report:
        lines += ["", f"figures written to {report['plot']}"]
    return "\n".join(lines)


@app.command("train-ppo")
def train_ppo(
    out: Annotated[Path, typer.Option("--out", help="Write the model file here.")],
    bins: BinsOption = 10,
    horizon: HorizonOption = None,
    sigma: SigmaOption = 0.5,
    target: TargetOption = None,
    target_counts: CountsOption = None,
    episodes: Annotated[
        int | None, typer.Option("--episodes", help="Training budget (default: documented).")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Training seed.")] = 0,
    as_json: JsonOption = False,
) -> None:
    """Train the PPO planner (stable-baselines3) and save it with its metadata."""
    from demoshape.planning import ppo_training

    with _usage_errors():
        problem = build_problem(bins, horizon, sigma, target, target_counts)
        budget = ppo_training.DEFAULT_EPISODES if episodes is None else episodes
        if budget < 1:
            raise UsageError("--episodes must be at least 1")
        model = ppo_training.train_ppo(problem, episodes=budget, seed=seed, progress=not as_json)
    checksum = model.save(out)
    result = {
        "file": str(out),
        "checksum": checksum,
        "problem": problem.describe(),
        "episodes": budget,
        "seed": seed,
        "seconds": model.metadata["training_seconds"],
    }
    _emit(
        result,
        as_json,
        lambda r: (
            f"trained {r['episodes']} episodes in {r['seconds']:.1f} s; "
            f"model written to {r['file']}"
        ),
    )


@app.command()
def serve(
    host: Annotated[str, typer.Option("--host", help="Interface to listen on.")] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port", help="TCP port.")] = 8000,
) -> None:
    """Run the study server (API, pages) on ``DATABASE_URL``, migrating it first."""
    from demoshape.web.server import serve as run_server

    with _usage_errors():
        if not 0 < port < 65536:
            raise UsageError("--port must be between 1 and 65535")
    run_server(host, port)


token_app = typer.Typer(help="API tokens for scripts (Authorization: Bearer <token>).")
app.add_typer(token_app, name="token")


@token_app.command("create")
def token_create(
    name: Annotated[str, typer.Argument(help="What the token is for, e.g. 'analysis-script'.")],
) -> None:
    """Issue a named API token on ``DATABASE_URL`` and print it (shown only once)."""
    from demoshape.web.server import create_token

    with _usage_errors():
        if not name.strip():
            raise UsageError("the token needs a name")
        value = create_token(name.strip())
    typer.echo(value)


@contextmanager
def _backup_errors() -> Iterator[None]:
    """A backup or restore that cannot go ahead as a usage error (exit code 2)."""
    from demoshape.store.backup import BackupError

    try:
        yield
    except BackupError as exc:
        raise UsageError(str(exc)) from None


def _studies(count: int) -> str:
    return f"{count} {'study' if count == 1 else 'studies'}"


@app.command()
def backup(
    to: Annotated[Path, typer.Option("--to", help="The backup file (replaced atomically).")],
    as_json: JsonOption = False,
) -> None:
    """Back up ``DATABASE_URL``: SQLite's online backup, or pg_dump's custom format.

    Safe while the server runs.
    """
    from demoshape.settings import Settings
    from demoshape.store.backup import backup as run_backup

    with _usage_errors(), _backup_errors():
        result = run_backup(Settings().database_url, to)
    _emit(
        result.as_dict(),
        as_json,
        lambda r: f"backed up {_studies(r['studies'])} ({r['database']}) to {r['file']}",
    )


@app.command()
def restore(
    file: Annotated[Path, typer.Argument(help="A file written by 'demoshape backup'.")],
    force: Annotated[
        bool, typer.Option("--force", help="Replace a database that already holds studies.")
    ] = False,
    as_json: JsonOption = False,
) -> None:
    """Replace ``DATABASE_URL`` with a backup (checked first), then migrate it to head.

    Stop the server first.
    """
    from demoshape.settings import Settings
    from demoshape.store.backup import restore as run_restore

    with _usage_errors(), _backup_errors():
        result = run_restore(Settings().database_url, file, force=force)
    _emit(
        result.as_dict(),
        as_json,
        lambda r: (
            f"restored {_studies(r['studies'])} ({r['database']}) from {r['file']}"
            + (f", replacing {r['replaced_studies']}" if r["replaced_studies"] else "")
        ),
    )


@app.command("simulate-study")
def simulate_study(
    server: Annotated[str, typer.Option("--server", help="The study server's URL.")],
    participants: Annotated[
        int, typer.Option("--participants", help="Simulated participants K.")
    ] = 17,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the simulated teachers.")] = 0,
    token: Annotated[
        str | None,
        typer.Option("--token", envvar="DEMOSHAPE_API_TOKEN", help="API token (Bearer)."),
    ] = None,
    study: Annotated[
        int | None, typer.Option("--study", help="Use this study instead of a new one.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Run K simulated participants through a running server and print the analysis table."""
    import httpx

    from demoshape.sim.study_runner import StudyRunError, render_table, run_simulated_study

    with _usage_errors():
        try:
            result = run_simulated_study(server, token, participants, seed, study)
        except StudyRunError as exc:
            raise UsageError(str(exc)) from None
        except httpx.TransportError as exc:
            raise UsageError(f"cannot reach {server}: {exc}") from None
    _emit(result, as_json, render_table)


# -- The paper's data, a stored study's analysis and behavioural cloning (§IV-B, §V-B) ------

StudyNameOption = Annotated[str, typer.Option("--study", help="The study's name.")]


@contextmanager
def _study_errors() -> Iterator[None]:
    """The study domain's errors as usage errors (one line on stderr, exit code 2)."""
    from demoshape.study.errors import StudyError

    try:
        yield
    except StudyError as exc:
        raise UsageError(str(exc)) from None


@app.command("import-paper-data")
def import_paper_data(
    path: Annotated[Path, typer.Argument(help="The paper's data folder (or one task's).")],
    task: Annotated[str, typer.Option("--task", help="forward or backward.")] = "forward",
    study: Annotated[
        str | None, typer.Option("--study", help="Study name (default paper-ballthrow-TASK).")
    ] = None,
    include_pilot: Annotated[
        bool, typer.Option("--include-pilot", help="Also import the pilot participants.")
    ] = False,
    as_json: JsonOption = False,
) -> None:
    """Import the paper's published demonstrations into a new study on ``DATABASE_URL``."""
    from demoshape.study.local import open_service
    from demoshape.study.paper_import import import_paper_data as run_import

    with _usage_errors(), _study_errors():
        if task not in ("forward", "backward"):
            raise UsageError("--task must be 'forward' or 'backward'")
        with open_service() as service:
            report = run_import(service, path, task, study, include_pilot)
    _emit(
        report.as_dict(),
        as_json,
        lambda r: (
            f"imported {r['participants']} participants ({r['pilots']} pilots), "
            f"{r['demonstrations']} demonstrations of the {r['task']} task into study "
            f"{r['study_name']!r} (id {r['study_id']})"
        ),
    )


def _render_test(kind: str, test: dict[str, Any] | None) -> str:
    """``kind t(df) = t, p, d`` of a comparison's JSON (null statistics shown as n/a)."""
    if test is None:
        return "no test (fewer than two values per group)"

    def number(key: str, digits: int) -> str:
        return "n/a" if test[key] is None else f"{test[key]:.{digits}f}"

    p = test["p"]
    p_text = "p = n/a" if p is None else "p < .001" if p < 0.001 else f"p = {p:.3f}"
    return f"{kind} t({test['df']:g}) = {number('t', 2)}, {p_text}, d = {number('cohens_d', 2)}"


def _render_analysis(result: dict[str, Any]) -> str:
    lines = [f"Study {result['study']['name']!r} (id {result['study']['id']})"]
    for task, entry in result["tasks"].items():
        deviation = entry["deviation"]
        if deviation is None:
            lines.append(f"{task}: no complete block")
            continue
        cells = [
            f"{c} M = {s['mean']:.3f} (SD {s['sd']:.3f}, n = {s['n']})"
            for c, s in deviation["summaries"].items()
        ]
        lines.append(f"{task}: e_dev " + "; ".join(cells))
        lines.append("  " + _render_test("paired", deviation["comparison"]))
    for item in result["questionnaire"]:
        test = _render_test("independent", item["comparison"])
        lines.append(f"questionnaire {item['item']}: {test}")
    for task, sets in (result["bc"] or {}).items():
        for name, entry in sets.items():
            cells = [f"{c} {s['mean']:.3f} ({s['sd']:.3f})" for c, s in entry["summaries"].items()]
            lines.append(f"BC {task} {name}: e_dist " + ", ".join(cells))
            lines.append("  " + _render_test("paired", entry["comparison"]))
    lines += [f"report written to {path}" for path in result.get("report", [])]
    return "\n".join(lines)


@app.command()
def analyze(
    study: StudyNameOption,
    as_json: JsonOption = False,
    report: Annotated[
        Path | None, typer.Option("--report", help="Write Markdown reports with figures here.")
    ] = None,
    bc: Annotated[
        Path | None,
        typer.Option("--bc", help="Models folder with evaluation.json (default: the study's)."),
    ] = None,
) -> None:
    """The study's analysis (§V-B): e_dev, paired t-test, Cohen's d, questionnaire, BC."""
    from demoshape.analysis.study_analysis import analyse_study
    from demoshape.analysis.study_report import write_study_reports
    from demoshape.study import bc_runs
    from demoshape.study.analysis_records import read_study_data, study_named
    from demoshape.study.local import open_service

    with _usage_errors(), _study_errors(), open_service() as service:
        info = study_named(service, study)
        data = read_study_data(service, info.study.id)
        models = bc or bc_runs.default_models_dir(service.data_dir, info.study.id)
        errors = None
        if bc is not None or (models / bc_runs.EVALUATION).is_file():
            errors = bc_runs.read_evaluation(models, data.name)
        analysis = analyse_study(data, errors)
        result = analysis.as_dict()
        if report is not None:
            result["report"] = [str(p) for p in write_study_reports(report, analysis)]
    _emit(result, as_json, _render_analysis)


@app.command("train-bc")
def train_bc(
    study: StudyNameOption,
    condition: Annotated[
        str | None, typer.Option("--condition", help="natural or active (default both).")
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", help="Models folder (default DATA_DIR/bc/study-ID).")
    ] = None,
    epochs: Annotated[int, typer.Option("--epochs", help="Training epochs (paper: 300).")] = 300,
    seed: Annotated[int, typer.Option("--seed", help="Training seed.")] = 0,
    as_json: JsonOption = False,
) -> None:
    """Train the paper's BC policy per task and condition on the study's demonstrations."""
    from demoshape.learning.bc import BCConfig
    from demoshape.study import bc_runs
    from demoshape.study.analysis_records import study_named
    from demoshape.study.export import read_study
    from demoshape.study.local import open_service

    with _usage_errors(), _study_errors(), open_service() as service:
        if condition not in (None, "natural", "active"):
            raise UsageError("--condition must be 'natural' or 'active'")
        if epochs < 1:
            raise UsageError("--epochs must be at least 1")
        records = read_study(service, study_named(service, study).study.id)
        conditions = [condition] if condition else ["natural", "active"]
        config = BCConfig(epochs=epochs, seed=seed)
        policies = bc_runs.train_study(records, conditions, config, progress=not as_json)
        folder = out or bc_runs.default_models_dir(service.data_dir, records.study_id)
        manifest = bc_runs.save_models(folder, records, policies) | {"folder": str(folder)}
    _emit(
        manifest,
        as_json,
        lambda m: "\n".join(
            [
                f"{e['task']} {e['condition']}: {e['transitions']} pairs, loss "
                f"{e['first_loss']:.4f} -> {e['final_loss']:.4f} in {e['epochs']} epochs, "
                f"{e['file']}"
                for e in m["models"]
            ]
            + [f"models written to {m['folder']}"]
        ),
    )


@app.command("evaluate-bc")
def evaluate_bc(
    study: StudyNameOption,
    models: Annotated[Path, typer.Option("--models", help="The folder train-bc wrote.")],
    as_json: JsonOption = False,
) -> None:
    """Roll the study's BC policies out in the simulated Pepper on the paper's test sets."""
    from demoshape.sim import BallisticSimulator, hand_positions
    from demoshape.study import bc_runs

    def fk(q: Any) -> Any:
        return hand_positions(q)[0]

    with _usage_errors(), BallisticSimulator() as sim:
        evaluation = bc_runs.evaluate_models(models, study, fk, sim.landing_distance)
    _emit(
        evaluation,
        as_json,
        lambda r: (
            "\n".join(
                f"{task} {s['name']}: "
                + ", ".join(
                    f"{c} e_dist {v['mean']:.3f} (SD {v['sd']:.3f})"
                    for c, v in s["summaries"].items()
                )
                for task, sets in r["tasks"].items()
                for s in sets
            )
            + f"\nresults written to {models / bc_runs.EVALUATION}"
        ),
    )
