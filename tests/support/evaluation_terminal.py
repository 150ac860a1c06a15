"""``demoshape evaluate-bc --robot`` as a separate process, answered at its prompts.

The command prompts on stderr and reads stdin, as at a terminal; the test reads stderr as it
comes and answers each prompt when it appears (waiting on a condition, never sleeping).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

PROMPT = re.compile(r"trial (\d+)/(\d+)[^\n]*: $")
TIMEOUT_S = 180.0


class EvaluationProcess:
    """One ``evaluate-bc`` run; :meth:`prompt` waits for the next question."""

    def __init__(self, arguments: Sequence[str], environment: dict[str, str]) -> None:
        code = "from demoshape.cli import main; main()"
        self.process = subprocess.Popen(
            [sys.executable, "-c", code, "evaluate-bc", *arguments],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=os.environ | environment,
        )
        self.stderr = ""
        self._answered = 0
        self._changed = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.process.stderr is not None
        while character := self.process.stderr.read(1):
            with self._changed:
                self.stderr += character
                self._changed.notify_all()
        with self._changed:
            self._changed.notify_all()

    def prompt(self) -> str:
        """The next prompt not yet answered (AssertionError if the process ends first)."""

        def asked() -> bool:
            return bool(PROMPT.search(self.stderr[self._answered :])) or not self._reader.is_alive()

        with self._changed:
            assert self._changed.wait_for(asked, TIMEOUT_S), self.stderr
            match = PROMPT.search(self.stderr[self._answered :])
            assert match is not None, f"the command ended: {self.stderr}"
            line = self.stderr[self._answered :].rsplit("\n", 1)[-1]
            self._answered = len(self.stderr)
        return line

    def answer(self, text: str) -> None:
        """Type ``text`` and Enter."""
        assert self.process.stdin is not None
        self.process.stdin.write(text + "\n")
        self.process.stdin.flush()

    def interrupt(self) -> None:
        """Ctrl-C."""
        self.process.send_signal(signal.SIGINT)

    def finish(self) -> tuple[int, str, str]:
        """Wait for the end: exit code, stdout, stderr."""
        assert self.process.stdin is not None and self.process.stdout is not None
        self.process.stdin.close()
        out = self.process.stdout.read()
        code = self.process.wait(timeout=TIMEOUT_S)
        self._reader.join(TIMEOUT_S)
        self.process.stdout.close()
        return code, out, self.stderr


def environment(root: Path) -> dict[str, str]:
    """The database and data folder under ``root``, as the in-process commands use them."""
    return {
        "DATABASE_URL": f"sqlite:///{root / 'study.db'}",
        "DEMOSHAPE_DATA_DIR": str(root / "data"),
    }
