"""A client pinned to one worker of ``serve --workers K``.

A request is sent to one chosen worker by stopping the others (SIGSTOP) while its connection
is opened: only a running process can accept it, and a connection stays with the process that
accepted it.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator
from contextlib import contextmanager

import httpx

from demoshape.client import ApiClient, connect
from support.api import TOKEN
from support.server import Server

DEADLINE_S = 60.0


def client_port(response: httpx.Response) -> int:
    """The local port of the connection ``response`` came on."""
    stream = response.extensions["network_stream"]
    return int(stream.get_extra_info("client_addr")[1])


@contextmanager
def pinned(
    server: Server, index: int, token: str | None = TOKEN
) -> Iterator[tuple[ApiClient, int]]:
    """A client whose connection worker ``index`` accepted, and that connection's port."""
    others = [pid for k, pid in enumerate(server.worker_pids()) if k != index]
    with connect(server.url, token, timeout_s=DEADLINE_S) as api:
        for pid in others:
            os.kill(pid, signal.SIGSTOP)
        try:
            port = client_port(api.raw.health())
        finally:
            for pid in others:
                os.kill(pid, signal.SIGCONT)
        yield api, port


def on(port: int, response: httpx.Response) -> httpx.Response:
    """``response``, checked to have come on the pinned connection ``port``."""
    assert client_port(response) == port, "the connection moved to another worker"
    return response
