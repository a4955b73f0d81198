"""Every example of the OpenAPI document validates against its schema; the examples of
learned objects are the service's own results (services.schemas.examples)."""

from __future__ import annotations

from typing import Any

import jsonschema_rs
from fastapi.testclient import TestClient

from services.schemas.examples import EXAMPLES


def _errors(spec: dict[str, Any], schema: dict[str, Any], instance: Any) -> list[str]:
    root = {**schema, "components": spec["components"]}
    validator = jsonschema_rs.Draft202012Validator(root)
    return [f"{list(e.instance_path)}: {e.message[:160]}" for e in validator.iter_errors(instance)]


def _examples(spec: dict[str, Any]) -> list[tuple[str, dict[str, Any], Any]]:
    """``(where, schema, example)`` of every example in the document."""
    found: list[tuple[str, dict[str, Any], Any]] = []
    for name, schema in spec["components"]["schemas"].items():
        for example in schema.get("examples", []):
            found.append((f"components/{name}", {"$ref": f"#/components/schemas/{name}"}, example))
    for path, ops in spec["paths"].items():
        for method, op in ops.items():
            for param in op.get("parameters", []):
                for example in param["schema"].get("examples", []):
                    found.append((f"{method} {path} {param['name']}", param["schema"], example))
            for media, content in op.get("requestBody", {}).get("content", {}).items():
                for key, example in content.get("examples", {}).items():
                    found.append((f"{method} {path} {media} {key}", content["schema"],
                                  example["value"]))
    return found


def test_every_example_validates_against_its_schema(client: TestClient) -> None:
    spec = client.get("/openapi.json").json()
    examples = _examples(spec)
    assert len(examples) >= 40, len(examples)
    bad = {where: errs for where, schema, ex in examples if (errs := _errors(spec, schema, ex))}
    assert not bad, bad


def test_learned_examples_are_real_results(client: TestClient) -> None:
    """Each built example is in the document, and the learned ones say what learning says."""
    schemas = client.get("/openapi.json").json()["components"]["schemas"]
    assert set(EXAMPLES) <= set(schemas), set(EXAMPLES) - set(schemas)
    task = schemas["TaskOut"]["examples"][0]
    assert task["goal"] == {"all_objects": "near", "by_color": []}  # Fig. 24: every cube near
    assert len(task["demonstrations"]) == 4 and task["rules"]["color_eliminated"] is True
    domain = schemas["DomainOut"]["examples"][0]
    assert [a["name"] for a in domain["actions"]] == ["pull", "push"]  # Table 3
    pre = schemas["DemonstrationOut"]["examples"][0]["operations"][0]["pre"]
    assert pre["zone"] == "far" and pre["signed_distance"] > 0
    rollout = schemas["RolloutOut"]["examples"][0]
    assert rollout["positions"][0] == schemas["RolloutIn"]["examples"][0]["start"]
