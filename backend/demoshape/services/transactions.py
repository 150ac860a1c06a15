"""Where a request runs its short database work: on the event loop for SQLite, else a thread.

An embedded SQLite database answers without a network round trip and the writers of one
process take turns on one lock anyway, so a millisecond transaction costs no more on the event
loop than in a worker thread, and saves the two thread hand-offs; with 8 stations submitting
back to back those hand-offs (each one a GIL hand-over between threads) doubled the p99. On
PostgreSQL every statement waits on the network, which a worker thread lets other requests use.

The price: while another process holds SQLite's write lock (``demoshape import`` writing a
study, say), a write waiting for it holds up the event loop too, up to the busy timeout,
where before only its worker thread waited. Reads never wait in WAL mode.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Concatenate, ParamSpec, TypeVar

from starlette.concurrency import run_in_threadpool

from demoshape.services.context import ServiceContext

P = ParamSpec("P")
T = TypeVar("T")


async def run_transaction(
    context: ServiceContext,
    work: Callable[Concatenate[ServiceContext, P], T],
    *args: P.args,
    **kwargs: P.kwargs,
) -> T:
    """The use case ``work(context, *args, **kwargs)``, on the event loop when the database is
    embedded, else in a worker thread."""
    if context.embedded:
        return work(context, *args, **kwargs)
    return await run_in_threadpool(work, context, *args, **kwargs)
