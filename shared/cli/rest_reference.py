"""The trainer's REST API as its OpenAPI schema and as a Markdown reference.

`openapi_schema()` builds the trainer's app (`services.trainer.app.create_app`, with the
default settings: no token) without a registry or job runner (the schema needs neither)
and returns the document the running trainer serves at `/openapi.json`; `render(schema)` is
docs/rest.md: every route, its parameters, body and answers, then every schema's fields.
"""

from __future__ import annotations

import json
from typing import Any

METHODS = ("get", "post", "put", "delete", "patch")


def openapi_schema() -> dict[str, Any]:
    from services.trainer.app import TrainerSettings, create_app

    app = create_app(registry=None, runner=None, settings=TrainerSettings())  # type: ignore[arg-type]
    return app.openapi()


def render(schema: dict[str, Any], header: str) -> str:
    lines = [
        header,
        "",
        f"# {schema['info']['title']}: REST reference",
        "",
        f"{schema['info'].get('description', '')} API version {schema['info']['version']}.",
        "",
        "This page is rendered from the trainer's OpenAPI schema, committed beside it as "
        "[openapi.json](openapi.json). A running trainer serves the same document at "
        "`/openapi.json` and an interactive page at `/docs` (with the defaults, "
        "`http://127.0.0.1:8000/docs`). How to use the API, with examples: "
        "[trainer.md](trainer.md).",
        "",
        "- Every 4xx answer is a `Problem`: `detail`, one line naming the field at fault, "
        "and `errors`, pydantic's list; a bad request changes nothing stored.",
        "- With `attractor trainer --token TOKEN`, every POST, PUT and DELETE needs "
        "`Authorization: Bearer TOKEN` (401 without); reading stays open.",
        "- A full job queue answers 429 with `Retry-After`.",
        "",
        "## Routes",
        "",
        "| method | path | what | answers |",
        "|---|---|---|---|",
    ]
    operations = list(_operations(schema))
    for method, path, op in operations:
        link = f"[`{path}`](#{_anchor(method, path)})"
        summary, answers = _cell(op.get("summary", "")), ", ".join(_successes(op))
        lines.append(f"| {method.upper()} | {link} | {summary} | {answers} |")
    for method, path, op in operations:
        lines += ["", f"### {method.upper()} {path}", "", *_operation(op)]
    lines += ["", "## Schemas"]
    for name, item in schema.get("components", {}).get("schemas", {}).items():
        lines += ["", f"### {name}", ""]
        if item.get("description"):
            lines += [_cell(item["description"]), ""]
        required = set(item.get("required", []))
        lines += ["| field | type | required | default | description |", "|---|---|---|---|---|"]
        for field, spec in item.get("properties", {}).items():
            default = f"`{json.dumps(spec['default'])}`" if "default" in spec else ""
            lines.append(
                f"| `{field}` | {_cell(_type(spec))} | {'yes' if field in required else 'no'} | "
                f"{_cell(default)} | {_cell(spec.get('description', ''))} |"
            )
    return "\n".join(lines) + "\n"


def _operation(op: dict[str, Any]) -> list[str]:
    """One route's summary and description, parameters, body and answers (not the 4xx)."""
    description = " ".join((op.get("description") or "").split())
    lines = [f"**{op.get('summary', '')}**" + (f": {_cell(description)}" if description else "")]
    parameters = op.get("parameters", [])
    if parameters:
        lines += ["", "| parameter | in | type | required | description |", "|---|---|---|---|---|"]
        for p in parameters:
            spec = p.get("schema", {})
            about = p.get("description", "") or spec.get("description", "")
            cells = [f"`{p['name']}`", p["in"], _cell(_type(spec))]
            cells += ["yes" if p.get("required") else "no", _cell(about)]
            lines.append(f"| {' | '.join(cells)} |")
    body = op.get("requestBody")
    if body:
        kinds = [
            f"`{kind}` ({_cell(_type(content.get('schema', {})))})"
            for kind, content in body.get("content", {}).items()
        ]
        lines += ["", f"Body: {', '.join(kinds)}."]
    answers = [
        f"{status} {_cell(_answer(response))}"
        for status, response in op.get("responses", {}).items()
        if not status.startswith("4")
    ]
    return [*lines, "", f"Answers: {'; '.join(answers)}."]


def _operations(schema: dict[str, Any]):
    for path, item in schema.get("paths", {}).items():
        for method in METHODS:
            if method in item:
                yield method, path, item[method]


def _successes(op: dict[str, Any]) -> list[str]:
    return [status for status in op.get("responses", {}) if not status.startswith("4")]


def _answer(response: dict[str, Any]) -> str:
    content = response.get("content", {})
    shapes = [_type(c["schema"]) if c.get("schema") else f"`{kind}`" for kind, c in content.items()]
    description = response.get("description", "")
    if description == "Successful Response":
        description = ""
    return ", ".join(part for part in (*shapes, description) if part) or "no body"


def _type(spec: dict[str, Any]) -> str:
    """A schema as a short type: `DatasetInfo`, list of `DatasetInfo`, string (pattern ...)."""
    if "$ref" in spec:
        name = spec["$ref"].rsplit("/", 1)[-1]
        return f"[`{name}`](#{name.lower()})"
    if "anyOf" in spec:
        kinds = [_type(s) for s in spec["anyOf"] if s.get("type") != "null"]
        nullable = any(s.get("type") == "null" for s in spec["anyOf"])
        return " or ".join(kinds) + (" or null" if nullable else "")
    if "enum" in spec:
        return "one of " + ", ".join(f"`{v}`" for v in spec["enum"])
    kind = spec.get("type", "any")
    if kind == "array":
        return f"list of {_type(spec.get('items', {}))}"
    if kind == "object" and isinstance(spec.get("additionalProperties"), dict):
        return f"object of {_type(spec['additionalProperties'])}"
    limits = [
        f"{word} {_number(spec[key])}"
        for key, word in (
            ("minimum", ">="),
            ("exclusiveMinimum", ">"),
            ("maximum", "<="),
            ("exclusiveMaximum", "<"),
            ("minItems", "at least"),
        )
        if key in spec
    ]
    limits += [f"{key} `{spec[key]}`" for key in ("pattern", "format") if key in spec]
    return kind + (f" ({', '.join(limits)})" if limits else "")


def _number(value: float | int) -> str:
    return str(int(value)) if float(value).is_integer() else f"{value:g}"


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _anchor(method: str, path: str) -> str:
    """GitHub's anchor of the heading `METHOD PATH`: lower case, spaces to hyphens, the
    punctuation it drops (`/`, `{`, `}`, `.`) dropped."""
    text = f"{method} {path}".lower()
    return "".join(c for c in text if c.isalnum() or c in " -_").replace(" ", "-")
