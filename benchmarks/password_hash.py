"""What one password check costs: Argon2id at OWASP's parameters against scrypt at OWASP's
N=2^17, r=8, p=1 and the scrypt at N=2^14 of earlier versions.

Each is timed ``--repeats`` times on one core (the server checks one password at a time: see
``demoshape.services.accounts``); the memory is what the parameters require (Argon2: m KiB;
scrypt: 128 * N * r bytes). The table gives the median and the slowest check.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/password_hash.py \
        [--repeats 20] [--json]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import time
from collections.abc import Callable

from demoshape.store.passwords import PasswordHashing

PASSWORD = "a long enough password"


def _argon2() -> Callable[[], object]:
    hashing = PasswordHashing("owasp")
    stored = hashing.hash(PASSWORD)
    return lambda: hashing.matches(PASSWORD, stored)


def _scrypt(n: int) -> Callable[[], object]:
    return lambda: hashlib.scrypt(
        PASSWORD.encode(), salt=b"s" * 16, n=n, r=8, p=1, maxmem=256 * 1024 * 1024
    )


SCHEMES: dict[str, tuple[Callable[[], Callable[[], object]], float]] = {
    "argon2id m=19 MiB t=2 p=1 (OWASP)": (_argon2, 19.0),
    "scrypt N=2^17 r=8 p=1 (OWASP)": (lambda: _scrypt(2**17), 128.0),
    "scrypt N=2^14 r=8 p=1 (before)": (lambda: _scrypt(2**14), 16.0),
}


def main() -> None:
    """Time each scheme's check and print the table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--json", action="store_true")
    arguments = parser.parse_args()
    rows = []
    for name, (build, memory_mib) in SCHEMES.items():
        check = build()
        times = []
        for _ in range(arguments.repeats):
            started = time.perf_counter()
            check()
            times.append((time.perf_counter() - started) * 1000)
        rows.append(
            {
                "scheme": name,
                "memory_mib": memory_mib,
                "median_ms": round(statistics.median(times), 1),
                "max_ms": round(max(times), 1),
            }
        )
    if arguments.json:
        print(json.dumps(rows, indent=2))
        return
    print("| scheme | memory | median | max |\n|---|---|---|---|")
    for row in rows:
        print(
            f"| {row['scheme']} | {row['memory_mib']:.0f} MiB | {row['median_ms']} ms "
            f"| {row['max_ms']} ms |"
        )


if __name__ == "__main__":
    main()
