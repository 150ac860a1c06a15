"""Reading the container files (docker-compose.yml, the Dockerfile) and what they are checked
against (the settings' variables, the serve command's port), for
tests/deployment/test_deployment.py.
"""

from __future__ import annotations

import inspect
import json
import re
import shlex
from pathlib import Path
from typing import Any

import yaml

from demoshape import cli
from demoshape.settings import Settings

ROOT = Path(__file__).resolve().parents[2]


def compose() -> dict[str, Any]:
    data = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
    assert isinstance(data, dict)
    return data


def services() -> dict[str, dict[str, Any]]:
    return dict(compose()["services"])


def environment(service: dict[str, Any]) -> dict[str, str | None]:
    """A service's environment as a mapping (a name without a value: passed through)."""
    raw = service.get("environment", {})
    if isinstance(raw, list):
        named = (item.partition("=") for item in raw)
        return {name: value if sep else None for name, sep, value in named}
    return {name: None if value is None else str(value) for name, value in raw.items()}


def interpolated(value: str) -> str:
    """``value`` as Compose interpolates it with no variable set (every default taken)."""
    return re.sub(r"\$\{[A-Za-z_][A-Za-z0-9_]*:-([^}]*)\}", r"\1", value)


def published(service: dict[str, Any]) -> dict[int, int]:
    """Container port -> host port, from the short ``"HOST:CONTAINER"`` syntax."""
    mapping = {}
    for entry in service.get("ports", []):
        host, container = str(entry).rsplit(":", 1)
        mapping[int(container)] = int(host.rsplit(":", 1)[-1])
    return mapping


def dockerfile() -> list[tuple[str, str]]:
    """The Dockerfile's instructions as (KEYWORD, arguments), continuations joined."""
    instructions: list[tuple[str, str]] = []
    pending = ""
    for line in (ROOT / "Dockerfile").read_text().splitlines():
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if stripped.endswith("\\"):
            pending += stripped[:-1] + " "
            continue
        keyword, _, rest = (pending + stripped).partition(" ")
        instructions.append((keyword.upper(), rest.strip()))
        pending = ""
    assert not pending, "the Dockerfile ends inside a continued line"
    return instructions


def stage(name: str = "") -> list[tuple[str, str]]:
    """The instructions of the stage ``FROM … AS name`` (no name: the last, the image that runs)."""
    instructions = dockerfile()
    starts = [i for i, (keyword, _) in enumerate(instructions) if keyword == "FROM"]
    ends = [*starts[1:], len(instructions)]
    named = {
        instructions[i][1].split()[-1] if " AS " in instructions[i][1] else "": i for i in starts
    }
    start = named[name] if name else starts[-1]
    return instructions[start : ends[starts.index(start)]]


def final_stage() -> list[tuple[str, str]]:
    """The instructions of the last stage (the image that runs)."""
    return stage()


def copied(instructions: list[tuple[str, str]]) -> dict[Path, str]:
    """Each COPY's targets (under the WORKDIR before it) -> the source, ``stage:`` in front."""
    targets: dict[Path, str] = {}
    workdir = "/"
    for keyword, rest in instructions:
        workdir = str(Path(workdir, rest)) if keyword == "WORKDIR" else workdir
        if keyword != "COPY":
            continue
        *sources, destination = rest.split()
        origin = next((s.removeprefix("--from=") + ":" for s in sources if s[:7] == "--from="), "")
        for source in (s for s in sources if not s.startswith("--")):
            # A folder (``dir/``) lands as the destination, a file inside a destination ``dir/``.
            inside = destination.endswith("/") and not source.endswith("/")
            target = Path(workdir, destination, Path(source).name if inside else "")
            targets[target.resolve()] = origin + source.rstrip("/")
    return targets


def dockerfile_env() -> dict[str, str]:
    env: dict[str, str] = {}
    for keyword, rest in final_stage():
        if keyword == "ENV":
            for pair in shlex.split(rest):
                name, _, value = pair.partition("=")
                env[name] = value
    return env


def exec_form(rest: str) -> list[str]:
    value = json.loads(rest)
    assert isinstance(value, list), f"not the exec (JSON) form: {rest}"
    return [str(part) for part in value]


def settings_env_names() -> set[str]:
    """The environment variables that ``Settings`` reads."""
    prefix = Settings.model_config.get("env_prefix", "")
    names = set()
    for name, field in Settings.model_fields.items():
        alias = field.validation_alias
        names.add(alias if isinstance(alias, str) else f"{prefix}{name}".upper())
    return names


def default(field: str) -> Any:
    return Settings.model_fields[field].default


def serve_port_default() -> int:
    port = inspect.signature(cli.serve).parameters["port"].default
    assert isinstance(port, int)
    return port


def readme_deployment() -> str:
    text = (ROOT / "README.md").read_text()
    match = re.search(r"^## Deployment\b.*?(?=^## |\Z)", text, flags=re.M | re.S)
    assert match, "the README has no '## Deployment' section"
    return match.group(0)
