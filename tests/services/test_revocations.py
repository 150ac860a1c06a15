"""A revocation in any thread wakes the 3D page's sockets waiting on the event loop."""

from __future__ import annotations

import asyncio
import threading

from demoshape.services.revocations import Revocations
from support.event_loops import run_apart


def test_a_revocation_in_another_thread_wakes_every_subscriber() -> None:
    revocations = Revocations()

    async def scenario() -> None:
        with revocations.subscription() as first, revocations.subscription() as second:
            threading.Thread(target=revocations.notify).start()
            await asyncio.wait_for(asyncio.gather(first.wait(), second.wait()), 10.0)
        revocations.notify()  # after the subscriptions: it reaches nobody, breaks nothing

    run_apart(scenario())
