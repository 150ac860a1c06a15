"""The FastAPI application factory."""

from __future__ import annotations

import gc
from collections.abc import AsyncIterator, Callable
from contextlib import AbstractAsyncContextManager, asynccontextmanager
from dataclasses import dataclass

from fastapi import FastAPI
from starlette.concurrency import run_in_threadpool

from demoshape.services import backups
from demoshape.services.backups import MigrationReport
from demoshape.services.context import ServiceContext, context_for
from demoshape.services.health import HealthChecks
from demoshape.services.startup import StartupReport, prepare
from demoshape.services.storage_health import storage_watch
from demoshape.settings import Settings
from demoshape.station import attachment
from demoshape.station.desk import LocalDesk, RobotDesk
from demoshape.station.link import LinkAddress, RemoteDesk
from demoshape.viz.process import VizAddress, VizProcess, start_viz_process
from demoshape.web import api_docs, favicon, pages, problems, request_log, viz_proxy
from demoshape.web.body_limit import BodyLimit
from demoshape.web.login_gate import LoginGate
from demoshape.web.openapi_problems import ApiApp
from demoshape.web.routes import (
    analysis,
    auth,
    erasures,
    health,
    participants,
    questionnaire,
    refused_entries,
    robot,
    session_notes,
    station,
    studies,
)
from demoshape.web.security_headers import SecurityHeaders

# Routes are matched router by router: the stations' routes come first.
_ROUTERS = (
    participants,
    erasures,
    refused_entries,
    session_notes,
    robot,
    station,
    studies,
    questionnaire,
    health,
    auth,
    analysis,
)


def _announce_migration(report: MigrationReport) -> None:
    if not report.migrated or not report.before:  # nothing applied, or a new database
        return
    steps = f"from {', '.join(sorted(report.before))} to {', '.join(sorted(report.after))}"
    if report.backup is not None:
        print(
            f"demoshape: migrated the database {steps}; the backup taken before is "
            f"{report.backup.path} (to go back: stop the server, install the earlier release "
            f"and run 'demoshape restore --force {report.backup.path}')",
            flush=True,
        )
    else:
        print(
            f"demoshape: warning: migrated the database {steps} without a backup: "
            f"{report.no_backup_reason}",
            flush=True,
        )


def announce(report: StartupReport) -> None:
    """Print the migrations applied and the backup taken before them, the admin's credentials
    the one time they are generated, and planner problems."""
    _announce_migration(report.migration)
    for problem in report.planner_problems:
        print(f"demoshape: planner unavailable for {problem}", flush=True)
    if report.admin_password is not None:
        print(
            f"demoshape: created the admin '{report.admin_username}' with password "
            f"'{report.admin_password}' (shown only now)",
            flush=True,
        )
    elif report.admin_created:
        print(
            f"demoshape: created the admin '{report.admin_username}' with the password "
            "from DEMOSHAPE_ADMIN_PASSWORD",
            flush=True,
        )
    if report.admin_password_ignored:
        print(
            f"demoshape: warning: DEMOSHAPE_ADMIN_PASSWORD is not the password of "
            f"'{report.admin_username}' (it is read only on the first run): to change it, run "
            f"'demoshape user passwd {report.admin_username}'",
            flush=True,
        )


@dataclass(frozen=True)
class WorkerOf:
    """The app is one of several worker processes: the server's parent process did the
    start-up (migrations, the admin, the planners), runs the 3D page at ``viz`` (None: off)
    and holds the station's robot, reached at ``robot``; a worker runs no checkpointer."""

    viz: VizAddress | None
    robot: LinkAddress


async def _start_up(app: FastAPI, settings: Settings, context: ServiceContext) -> VizProcess | None:
    """The start-up of the one server process: migrate, make the admin, start the 3D page."""
    report = await run_in_threadpool(prepare, settings, context)
    announce(report)
    viz = None
    if settings.viz_port:
        viz = await run_in_threadpool(start_viz_process, settings.database_url, settings.data_dir)
        print(f"demoshape: 3D page at /viz/ (its process on {viz.url})", flush=True)
    viz_proxy.start(app, None if viz is None else viz.address)
    return viz


def _desk(settings: Settings, worker: WorkerOf | None) -> RobotDesk:
    """The one process's robot desk, or a worker's link to its parent's."""
    if worker is None:
        return LocalDesk(attachment.connector(settings))
    return RemoteDesk(worker.robot)


def _api_app(lifespan: Callable[[FastAPI], AbstractAsyncContextManager[None]]) -> FastAPI:
    return ApiApp(
        title="demoshape study server",
        description="Per-participant sessions with counterbalanced conditions, planner-guided "
        "demonstrations, questionnaires and exports (Hou et al., §IV-B).",
        version="1",
        lifespan=lifespan,
        docs_url=None,
        redoc_url=None,
        swagger_ui_oauth2_redirect_url=None,
    )


def create_app(settings: Settings | None = None, worker: WorkerOf | None = None) -> FastAPI:
    """The app on ``settings`` (default: from the environment); start-up migrates the DB,
    unless the app is a ``worker`` of a server whose parent process did."""
    settings = settings or Settings()
    context = context_for(settings)
    context.robot = _desk(settings, worker)
    # The one process (or a server's parent) runs these threads; a worker runs none.
    checkpointer = context.wal_checkpointer() if worker is None else None
    schedule = backups.scheduler(settings) if worker is None else None
    context.background_solves = True

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        viz = None
        if worker is None:
            viz = await _start_up(app, settings, context)
        else:
            viz_proxy.start(app, worker.viz)
        # The solves start-up left (a restart's, or the ones a worker's parent freed).
        context.solver.wake()
        # Everything loaded so far (numpy, scipy, the planners, the ORM) lives as long as the
        # server: keeping it out of the collector's sweeps removes tens of ms from the p99.
        gc.collect()
        gc.freeze()
        for thread in (checkpointer, schedule):
            if thread is not None:
                thread.start()
        if worker is None:
            attachment.attach_from_settings(context.robot, settings)
        yield
        await run_in_threadpool(context.robot.close)
        await viz_proxy.stop(app)
        if viz is not None:
            viz.stop()
        for thread in (schedule, checkpointer):
            if thread is not None:
                thread.stop()
        context.dispose()

    app = _api_app(lifespan)
    app.state.settings = settings
    app.state.context = context
    app.state.worker = worker
    app.state.health = HealthChecks(context, storage_watch(settings, checkpointer, schedule))
    problems.install(app)
    for module in _ROUTERS:
        app.include_router(module.router)
    api_docs.install(app)
    viz_proxy.install(app)
    pages.install(app)
    app.include_router(favicon.router)
    app.add_middleware(BodyLimit)
    app.add_middleware(LoginGate, context=context)
    request_log.install(app)
    app.add_middleware(SecurityHeaders)  # outermost: the log's 500 and the 413 get it too
    return app
