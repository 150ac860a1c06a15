"""Real servers shared by a test process: each started on first use and stopped when it ends.

A server start costs 7-30 s (the imports of torch and pybullet, under the load of a parallel
run), so the tests that only talk to a server over HTTP share one per kind instead of starting
their own: the plain one (SQLite, the 3D page off), one with the 3D page on, and one per
database backend (``postgresql:2``: PostgreSQL served by 2 workers). The price is that such a
test must leave nothing behind that another's assertions see: each makes its own studies and
participants, and none stops, restarts or reconfigures a shared server (those start their own
with :class:`~support.server.Server`).
"""

from __future__ import annotations

from contextlib import ExitStack

import pytest

from support.postgres import PostgresServer
from support.server import Server, running_server


class SharedServers:
    """The plain server and the 3D page's of one test process, started on first use."""

    def __init__(self, stack: ExitStack, tmp_path_factory: pytest.TempPathFactory) -> None:
        self._stack = stack
        self._tmp_path_factory = tmp_path_factory
        self._servers: dict[str, Server] = {}

    def plain(self) -> Server:
        """The server on a fresh SQLite file with the 3D page off."""
        return self._started("plain", viz_port=0)

    def viz(self) -> Server:
        """The server on a fresh SQLite file with the 3D page on (at ``/viz/``)."""
        return self._started("viz", viz_port=1)

    def _started(self, kind: str, viz_port: int) -> Server:
        if kind not in self._servers:
            root = self._tmp_path_factory.mktemp(f"shared-{kind}-server")
            self._servers[kind] = self._stack.enter_context(running_server(root, viz_port=viz_port))
        return self._servers[kind]


class BackendServers:
    """A server per database backend, the 3D page off, started on first use: ``sqlite`` is the
    plain shared server; ``postgresql`` and ``postgresql:2`` (served by 2 workers) each serve a
    fresh database of the test process's PostgreSQL server."""

    def __init__(
        self,
        stack: ExitStack,
        tmp_path_factory: pytest.TempPathFactory,
        shared: SharedServers,
        postgres: PostgresServer,
    ) -> None:
        self._stack = stack
        self._tmp_path_factory = tmp_path_factory
        self._shared = shared
        self._postgres = postgres
        self._servers: dict[str, Server] = {}

    def on(self, served: str) -> Server:
        """The server of ``served``: ``sqlite``, ``postgresql`` or ``postgresql:2``."""
        backend, _, count = served.partition(":")
        if backend == "sqlite" and not count:
            return self._shared.plain()
        if backend != "postgresql":
            raise ValueError(f"no shared server serves {served!r}")
        if served not in self._servers:
            root = self._tmp_path_factory.mktemp(f"shared-postgresql-{count or 1}-server")
            url = self._stack.enter_context(self._postgres.database())
            self._servers[served] = self._stack.enter_context(
                running_server(root, url, workers=int(count or 1))
            )
        return self._servers[served]
