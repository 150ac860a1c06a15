"""The app's OpenAPI document: the problem schema its refusals refer to, and links.

The app whose OpenAPI document has the problem schema its refusals refer to, and links between
operations (what a response's id opens), so that a client or a stateful fuzzer can follow
them: create a study, enrol a participant in it, submit that participant's throws.

An optional header or query parameter is either absent or a value: FastAPI writes its schema
as "the value's or null", which a client would read as the text ``null``, so the null is left
out of the document.

:class:`~demoshape.web.routing.ApiRoute` puts each route's refusals in the document as
references to ``Problem``; this module adds ``Problem`` and ``FieldError`` to its components.
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI

from demoshape.web.problems import Problem


def _pointer(path: str) -> str:
    return path.replace("~", "~0").replace("/", "~1")


def link(method: str, path: str, **parameters: str) -> dict[str, Any]:
    """An OpenAPI link to the operation ``method path`` with runtime-expression ``parameters``."""
    return {"operationRef": f"#/paths/{_pointer(path)}/{method}", "parameters": parameters}


def links(expression: str, parameter: str, targets: dict[str, tuple[str, str]]) -> dict[str, Any]:
    """Links to each of ``targets`` (name: (method, path)), ``parameter`` from ``expression``."""
    return {
        name: link(method, path, **{parameter: expression})
        for name, (method, path) in targets.items()
    }


class ApiApp(FastAPI):
    """A FastAPI app whose OpenAPI document holds the problem schemas among its components."""

    def openapi(self) -> dict[str, Any]:
        """The document, built once: FastAPI's, with ``Problem`` and ``FieldError`` added."""
        if self.openapi_schema is None:
            document = super().openapi()
            schema = Problem.model_json_schema(ref_template="#/components/schemas/{model}")
            schemas = document.setdefault("components", {}).setdefault("schemas", {})
            schemas.update(schema.pop("$defs", {}))
            schemas["Problem"] = schema
            _without_null_parameters(document)
            self.openapi_schema = document
        return self.openapi_schema


def _without_null_parameters(document: dict[str, Any]) -> None:
    """Each parameter's schema "X or null" becomes X (a parameter is never null, only absent)."""
    for path in document.get("paths", {}).values():
        for operation in path.values():
            for parameter in operation.get("parameters", []):
                schema = parameter.get("schema", {})
                options = [o for o in schema.get("anyOf", []) if o != {"type": "null"}]
                if "anyOf" in schema and len(options) == 1 < len(schema["anyOf"]):
                    rest = {key: value for key, value in schema.items() if key != "anyOf"}
                    parameter["schema"] = rest | options[0]
