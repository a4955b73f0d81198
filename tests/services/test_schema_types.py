"""Response schemas are typed: a free-form JSON object is a listed, explained exception."""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI

#: The response properties that stay free-form objects, and why.
FREE_FORM = {
    "ErrorOut.details": "machine-readable context; its keys depend on the error code",
    "ErrorOut.errors": "pydantic's validation errors (422 only), as pydantic reports them",
    "SkillDetailOut.dmp": "the DMP's own serialization (vsl_sp.dmp), versioned by the library",
    "HealthOut.queue": "what the configured job queue reports about itself",
    "ExecutionOut.steps": "the executor's per-step report, documented in services/README.md",
    "ExecutionOut.plans": "the plans made during an execution, as the executor reports them",
    "ExecutionOut.order_used": "the executed plan steps, as the executor reports them",
}


def _free_form(schema: dict[str, Any]) -> bool:
    """Whether ``schema`` (a property, an array's items, an anyOf branch) is an untyped object."""
    if "anyOf" in schema:
        return any(_free_form(s) for s in schema["anyOf"])
    if schema.get("type") == "array":
        if "prefixItems" in schema:  # a tuple
            return any(_free_form(s) for s in schema["prefixItems"])
        return _free_form(schema.get("items", {}))
    if schema.get("type") == "object" and "properties" not in schema:
        extra = schema.get("additionalProperties", True)
        return extra is True or extra == {}
    return schema == {} or (
        schema.get("type") is None
        and "$ref" not in schema
        and "anyOf" not in schema
        and "enum" not in schema
        and "const" not in schema
    )


def _untyped(app: FastAPI) -> set[str]:
    schemas = app.openapi()["components"]["schemas"]
    out = set()
    for name, schema in schemas.items():
        if not name.endswith("Out") and name not in {"TaskExplanation", "PlanOut"}:
            continue
        for prop, sub in schema.get("properties", {}).items():
            if _free_form(sub):
                out.add(f"{name}.{prop}")
    return out


def test_only_the_listed_response_properties_are_free_form(app: FastAPI) -> None:
    assert _untyped(app) <= set(FREE_FORM), sorted(_untyped(app) - set(FREE_FORM))


def test_a_plan_and_an_explanation_are_typed_to_the_leaves(app: FastAPI) -> None:
    untyped = _untyped(app)
    for prop in (
        "PlanOut.actions",
        "PlanOut.state",
        "TaskExplanation.goal",
        "TaskExplanation.order",
    ):
        assert prop not in untyped
    schemas = app.openapi()["components"]["schemas"]
    assert schemas["PlanOut"]["properties"]["state"] == {
        "$ref": "#/components/schemas/PlanStateOut",
        "description": "The perceived initial state.",
    }
