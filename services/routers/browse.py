"""Read-only views the dashboard needs: paged lists, stored images, explanations, figures.

Each is an ordinary JSON (or PNG) endpoint of the API; the dashboard at ``/``
uses nothing else than the public API.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Annotated, Any, Literal, TypeVar

from fastapi import APIRouter, Path, Query, Response
from pydantic import BaseModel

from services import store, views
from services.codec import iso_utc, task_model_from_json
from services.deps import CameraQuery, DbSession, ScenesDep, SettingsDep, SkillName
from services.errors import ConflictError
from services.explain import DemonstrationRef, explain_task
from services.gallery import operation_image
from services.scenes import CAMERAS, live_scene
from services.schemas.browse import (
    CubePixel,
    ExecutionSummary,
    PaletteOut,
    PlanSummary,
    SceneSummary,
    SceneView,
    SkillFigure,
    TaskExplanation,
)
from services.schemas.common import error_responses
from vsl_sp.errors import NotFoundError

router = APIRouter()

Offset = Annotated[int, Query(ge=0, le=2**31 - 1, description="Rows to skip.")]
Limit = Annotated[int, Query(ge=1, le=store.MAX_PAGE, description="Rows in the page.")]
IdFilter = Annotated[str | None, Query(max_length=64)]


SummaryT = TypeVar("SummaryT", bound=BaseModel)


def _page_of(
    response: Response,
    page: tuple[Sequence[Any], int],
    model: type[SummaryT],
    **derived: Callable[[Any], Any],
) -> list[SummaryT]:
    """Summaries of a page of rows: the columns ``model`` names, ``created_at`` as ISO text,
    and the ``derived`` fields; the header ``X-Total-Count`` says how many rows there are."""
    rows, total = page
    response.headers["X-Total-Count"] = str(total)
    out = []
    for row in rows:
        fields = {k: getattr(row, k) for k in model.model_fields if k not in derived}
        fields["created_at"] = iso_utc(row.created_at)
        fields.update({k: fn(row) for k, fn in derived.items()})
        out.append(model(**fields))
    return out


@router.get(
    "/scenes",
    response_model=list[SceneSummary],
    tags=["scenes"],
    summary="List scenes (paged, newest first; X-Total-Count)",
)
def list_scenes(
    db: DbSession, response: Response, offset: Offset = 0, limit: Limit = 20
) -> list[SceneSummary]:
    """One page of scenes; the header ``X-Total-Count`` says how many there are."""
    return _page_of(
        response,
        store.list_scenes(db, offset, limit),
        SceneSummary,
        colors=lambda r: [str(o.get("color")) for o in r.spec.get("objects", [])],
    )


@router.get(
    "/plans",
    response_model=list[PlanSummary],
    tags=["plans"],
    summary="List plans (paged, newest first; X-Total-Count)",
)
def list_plans(
    db: DbSession,
    response: Response,
    task_id: IdFilter = None,
    offset: Offset = 0,
    limit: Limit = 20,
) -> list[PlanSummary]:
    """One page of plans, of one task if ``task_id`` is given."""
    page = store.list_plans(db, offset, limit, task_id)
    return _page_of(response, page, PlanSummary, n_actions=lambda r: len(r.actions))


@router.get(
    "/executions",
    response_model=list[ExecutionSummary],
    tags=["executions"],
    summary="List executions (paged, newest first; X-Total-Count)",
)
def list_executions(
    db: DbSession,
    response: Response,
    plan_id: IdFilter = None,
    offset: Offset = 0,
    limit: Limit = 20,
) -> list[ExecutionSummary]:
    """One page of executions, of one plan if ``plan_id`` is given."""
    return _page_of(response, store.list_executions(db, offset, limit, plan_id), ExecutionSummary)


@router.get(
    "/scenes/{scene_id}/pixels",
    response_model=SceneView,
    responses=error_responses(404, 422),
    tags=["scenes"],
    summary="Where each cube appears in a camera's image",
)
def scene_pixels(
    scene_id: str,
    db: DbSession,
    scenes: ScenesDep,
    camera: CameraQuery = "overhead",
) -> SceneView:
    """Each cube's centre projected with the camera's model (the cubes as they rest now)."""
    live = live_scene(db, scenes, scene_id)

    cubes = live.run(lambda sim: views.cube_pixels(sim, camera))
    return SceneView(camera=camera, cubes=[CubePixel(**c) for c in cubes])


@router.get(
    "/palette",
    response_model=PaletteOut,
    tags=["scenes"],
    summary="Colours a scene may contain, cameras it may be seen from",
)
def palette() -> PaletteOut:
    """The simulator's palette and cameras."""
    from sim import color_names, rgb

    names = list(color_names())
    hexes = {n: "#" + "".join(f"{round(255 * v):02x}" for v in rgb(n)) for n in names}
    return PaletteOut(colors=names, rgb=hexes, cameras=list(CAMERAS))


@router.get(
    "/tasks/{task_id}/explanation",
    response_model=TaskExplanation,
    responses=error_responses(404, 409),
    tags=["tasks"],
    summary="A task's learned goal and order in words and PDDL, with their evidence",
)
def explain(task_id: str, db: DbSession) -> TaskExplanation:
    """Which demonstrations support the goal and each step of the order."""
    task = store.get_task_row(db, task_id)
    if task.model is None:
        raise ConflictError(f"task {task.id} has no demonstrations yet: nothing was learned")
    demos = [
        DemonstrationRef(d.id, d.index, d.demonstration) for d in store.demonstrations(db, task.id)
    ]
    return TaskExplanation(**explain_task(task_model_from_json(task.model), demos))


@router.get(
    "/tasks/{task_id}/demonstrations/{demonstration_id}/operations/{index}/{kind}.png",
    response_class=Response,
    responses={
        200: {"content": {"image/png": {"example": "<PNG bytes>"}}, "description": "RGB PNG"},
        **error_responses(404, 422),
    },
    tags=["tasks"],
    summary="A demonstrated operation's pre, post or annotated image",
)
def operation_png(
    task_id: str,
    demonstration_id: str,
    index: Annotated[int, Path(ge=0, le=63)],
    kind: Literal["pre", "post", "annotated"],
    db: DbSession,
    settings: SettingsDep,
) -> Response:
    """The images as submitted; ``annotated`` draws what perception saw on the post image."""
    demo = store.get_demonstration(db, task_id, demonstration_id)
    if index >= len(demo.actions):
        raise NotFoundError(
            f"demonstration {demo.id} has {len(demo.actions)} operation(s), no {index}",
            details={"resource": "operation"},
        )
    data = operation_image(settings.artifacts_dir, demo.id, index, kind, demo.camera)
    return Response(content=data, media_type="image/png", headers={"Cache-Control": "max-age=3600"})


@router.get(
    "/skills/{name}/figure",
    response_model=SkillFigure,
    responses=error_responses(404),
    tags=["skills"],
    summary="Data of a Fig. 19-like plot: recordings and the stored DMP's reproductions",
)
def get_skill_figure(
    name: SkillName, db: DbSession, settings: SettingsDep
) -> SkillFigure:
    """Each kept recording, and the stored DMP rolled out from a shifted start to its goal."""
    row = store.get_skill(db, name)
    return SkillFigure(**views.skill_figure(settings.artifacts_dir, row.name, row.dmp))
