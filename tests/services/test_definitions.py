"""One definition per concept across the service: the camera names, the PNG codec."""

from __future__ import annotations

from typing import Any, get_args

import numpy as np
from fastapi.testclient import TestClient

import services.images
import sim
import vsl_sp.perception
from services.scenes import CAMERAS
from services.schemas.tasks import CameraName
from vsl_sp.perception import BUILTIN_CAMERAS


def test_one_camera_list() -> None:
    assert get_args(CameraName) == CAMERAS == sim.CAMERAS == BUILTIN_CAMERAS


def test_one_png_codec() -> None:
    assert services.images.encode_png is vsl_sp.perception.encode_png
    image = np.zeros((48, 64, 3), np.uint8)
    image[10:20, 5:15] = (255, 128, 0)
    raw = services.images.b64_png(image)
    assert np.array_equal(services.images.decode_upload(raw, name="x"), image)



def _request_cameras(spec: dict[str, Any]) -> dict[str, Any]:
    """Every schema of a ``camera`` a request may carry: query parameters and properties of
    request bodies (inline or referenced), by where it is."""
    schemas = spec["components"]["schemas"]
    found: dict[str, Any] = {}
    for path, ops in spec["paths"].items():
        for method, op in ops.items():
            for param in op.get("parameters", []):
                if param["name"] == "camera":
                    found[f"{method} {path} ?camera"] = param["schema"]
            for media, content in op.get("requestBody", {}).get("content", {}).items():
                body = content["schema"]
                if "$ref" in body:
                    body = schemas[body["$ref"].rsplit("/", 1)[1]]
                if "camera" in body.get("properties", {}):
                    found[f"{method} {path} {media}"] = body["properties"]["camera"]
    return found


def _enum(schema: dict[str, Any]) -> list[str] | None:
    for branch in schema.get("anyOf", [schema]):
        if "enum" in branch:
            return list(branch["enum"])
    return None


def test_every_camera_a_request_names_is_the_library_list(client: TestClient) -> None:
    """The OpenAPI document offers exactly the library's cameras wherever a request names one."""
    cameras = _request_cameras(client.get("/openapi.json").json())
    assert len(cameras) >= 7, sorted(cameras)  # plans, executions, explore, tasks, images...
    wrong = {k: _enum(v) for k, v in cameras.items() if _enum(v) != list(BUILTIN_CAMERAS)}
    assert not wrong, wrong
