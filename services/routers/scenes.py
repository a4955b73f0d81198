"""Scenes: build simulated worlds, look at them, let the tutor demonstrate in them."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Query
from fastapi.responses import Response

from services import store
from services.db.models import SceneRow, new_id
from services.deps import CameraQuery, DbSession, ScenesDep, WriteAccess
from services.images import b64_png, encode_png
from services.scenes import (
    ground_truth,
    live_scene,
    sim_state,
    spec_from_json,
    tutor_move,
)
from services.schemas.common import error_responses
from services.schemas.scenes import ObjectOut, SceneCreate, SceneOut, TutorIn, TutorOut

router = APIRouter(tags=["scenes"])


def scene_out(row: SceneRow, objects: list[dict[str, Any]]) -> SceneOut:
    """The API view of a scene."""
    return SceneOut(
        id=row.id,
        seed=row.seed,
        borderline_offset=float(row.spec.get("borderline_offset", 0.0)),
        borderline_tilt_deg=float(row.spec.get("borderline_tilt_deg", 0.0)),
        objects=[ObjectOut(**o) for o in objects],
    )


@router.post(
    "/scenes",
    status_code=201,
    response_model=SceneOut,
    dependencies=[WriteAccess],
    responses=error_responses(401, 422),
    summary="Build a simulated scene",
)
def create_scene(body: SceneCreate, db: DbSession, scenes: ScenesDep) -> SceneOut:
    """Place the cubes (zone-placed ones at seeded random free spots) and settle the world.

    Unknown colours, unreachable or overlapping positions and impossible
    borderline offsets are 422.
    """
    spec_json = body.model_dump()
    spec = spec_from_json(spec_json)
    scene_id = new_id()
    live = scenes.build(scene_id, spec)
    try:
        objects, state = live.run(lambda sim: (ground_truth(sim), sim_state(sim)))
        state.update(version=0, tutor_moves=0)
        row = store.add_scene(db, scene_id, body.seed, spec_json, state)
    except BaseException:
        live.close()
        raise
    scenes.add(live)
    return scene_out(row, objects)


@router.get(
    "/scenes/{scene_id}",
    response_model=SceneOut,
    responses=error_responses(404),
    summary="A scene's ground truth",
)
def get_scene(scene_id: str, db: DbSession, scenes: ScenesDep) -> SceneOut:
    """Every cube's true position and zone (not what perception sees)."""
    live = live_scene(db, scenes, scene_id)
    return scene_out(store.get_scene(db, scene_id), live.run(ground_truth))


@router.get(
    "/scenes/{scene_id}/observation",
    response_class=Response,
    responses={
        200: {"content": {"image/png": {"example": "<PNG bytes>"}}, "description": "RGB PNG"},
        **error_responses(404, 422),
    },
    summary="What a camera sees now (PNG)",
)
def observe_scene(
    scene_id: str,
    db: DbSession,
    scenes: ScenesDep,
    camera: CameraQuery = "overhead",
    annotated: Annotated[
        bool, Query(description="Draw what perception sees (borderline, cubes, zones).")
    ] = False,
) -> Response:
    """Rest the arm, let the cubes settle, render the camera (640x480 RGB PNG)."""
    live = live_scene(db, scenes, scene_id)
    image, cam = live.run(lambda sim: (sim.observe(camera), sim.camera_model(camera)))
    if annotated:
        from vsl_sp.perception import annotate, perceive_scene

        image = annotate(image, perceive_scene(image, cam))
    return Response(content=encode_png(image), media_type="image/png")


@router.post(
    "/scenes/{scene_id}/tutor",
    response_model=TutorOut,
    dependencies=[WriteAccess],
    responses=error_responses(401, 404, 409, 422),
    summary="The tutor demonstrates one push or pull in the scene",
)
def tutor(scene_id: str, body: TutorIn, db: DbSession, scenes: ScenesDep) -> TutorOut:
    """Move one cube across the borderline as a human would, with pre/post images.

    The scene changes (and stays changed, across restarts too). Moves on one
    scene are serialized, across workers and replicas too: each answered move
    was applied on top of the one before; 409 ``conflict`` means it was not.
    """

    demo, objects = tutor_move(db, scenes, scene_id, body.object, body.action, body.camera)

    def pose(p: Any) -> dict[str, float | str | None]:
        return {
            "x": round(p.position[0], 5),
            "y": round(p.position[1], 5),
            "zone": None if p.zone is None else p.zone.value,
        }

    return TutorOut(
        action=demo.action,
        object=demo.cube,
        color=demo.color,
        camera=demo.camera,
        pre_png=b64_png(demo.pre_image),
        post_png=b64_png(demo.post_image),
        before=pose(demo.pre),
        after=pose(demo.post),
        objects=[ObjectOut(**o) for o in objects],
    )
