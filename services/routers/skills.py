"""Skills (IL): fit DMPs from demonstrations, read them, roll them out, teach them."""

from __future__ import annotations

from fastapi import APIRouter

from services import store
from services.deps import (
    DbSession,
    NewSkillName,
    ScenesDep,
    SettingsDep,
    SkillName,
    WriteAccess,
)
from services.exploration import explore_and_learn
from services.gallery import save_skill_recordings
from services.schemas.common import error_responses
from services.schemas.skills import (
    ExploreIn,
    ExploreOut,
    RolloutIn,
    RolloutOut,
    SkillDemonstrationsIn,
    SkillDetailOut,
    SkillOut,
    TeachIn,
    TeachOut,
    TrialOut,
)
from services.schemas.tasks import DomainOut
from services.skills import check_skill_name, fit_skill, rollout, teach_skills
from vsl_sp.dmp import DmpModel

router = APIRouter(tags=["skills"])

@router.post(
    "/skills/{name}/demonstrations",
    status_code=201,
    response_model=SkillOut,
    dependencies=[WriteAccess],
    responses=error_responses(401, 422),
    summary="Fit a skill's DMP to demonstrated trajectories",
)
def demonstrate_skill(
    name: NewSkillName, body: SkillDemonstrationsIn, db: DbSession, settings: SettingsDep
) -> SkillOut:
    """Fit (or refit) the DMP of skill ``name`` to these palm trajectories."""
    check_skill_name(name)
    fitted = fit_skill(body.trajectories, body.dt, name)
    save_skill_recordings(settings.artifacts_dir, name, body.dt, body.trajectories)
    row = store.upsert_skill(
        db, name, "demonstrations", fitted.n_demos, fitted.rmse_m, fitted.model.to_dict()
    )
    return SkillOut.of(row)


@router.post(
    "/skills/teach",
    status_code=201,
    response_model=TeachOut,
    dependencies=[WriteAccess],
    responses=error_responses(401, 422),
    summary="Teach the four sub-actions with the simulator's tutor",
)
def teach(body: TeachIn, db: DbSession, settings: SettingsDep) -> TeachOut:
    """Record ``demos_per_skill`` demonstrations of each sub-action and fit the DMPs.

    reach-before and move-forward make push, reach-after and move-backward make
    pull (the paper's section 5.2). Replaces those four skills.
    """
    rows, wall = teach_skills(db, body.demos_per_skill, body.seed, settings.artifacts_dir)
    return TeachOut(skills=[SkillOut.of(r) for r in rows], wall_s=round(wall, 3))


@router.post(
    "/skills/explore",
    status_code=201,
    response_model=ExploreOut,
    dependencies=[WriteAccess],
    responses=error_responses(401, 404, 409, 422),
    summary="The robot tries its own skills and learns the domain from them (Fig. 20)",
)
def explore(body: ExploreIn, db: DbSession, scenes: ScenesDep) -> ExploreOut:
    """Self-grounding: pull a far cube, push a near one, ``trials`` times, with the DMPs.

    Each trial's pre/post observations are perceived like a tutor's operation.
    A trial in which the tried cube crossed the line is stored as a labelled
    one-operation demonstration of the dedicated ``exploration`` task, source
    ``robot``, and the shared domain is relearned with it; any other trial
    (nothing moved, the cube stayed in its zone, a neighbour moved, the
    motion could not run) is stored as a failed trial and teaches nothing.
    409 without learned primitives. The scene changes (and stays changed).
    """
    done = explore_and_learn(db, scenes, scene_id=body.scene_id, trials=body.trials,
                             camera=body.camera, seed=body.seed)
    return ExploreOut(
        task_id=done.task_id,
        scene_id=body.scene_id,
        camera=body.camera,
        n_trials=len(done.trials),
        n_crossed=done.n_crossed,
        trials=[TrialOut(**t) for t in done.trials],
        domain=DomainOut.of(done.domain),
    )


@router.get("/skills", response_model=list[SkillOut], summary="List skills")
def list_skills(db: DbSession) -> list[SkillOut]:
    """Every stored movement primitive."""
    return [SkillOut.of(r) for r in store.list_skills(db)]


@router.get(
    "/skills/{name}",
    response_model=SkillDetailOut,
    responses=error_responses(404),
    summary="A skill with its DMP parameters",
)
def get_skill(name: SkillName, db: DbSession) -> SkillDetailOut:
    """The skill ``name`` and its DMP as JSON."""
    row = store.get_skill(db, name)
    return SkillDetailOut(**SkillOut.of(row).model_dump(), dmp=row.dmp)


@router.post(
    "/skills/{name}/rollout",
    response_model=RolloutOut,
    responses=error_responses(404, 422),
    summary="Generate a trajectory from a skill",
)
def rollout_skill(name: SkillName, body: RolloutIn, db: DbSession) -> RolloutOut:
    """Roll the DMP out from ``start`` to ``goal`` (defaults: the demonstrated ones)."""
    row = store.get_skill(db, name)
    dt, positions = rollout(
        name, DmpModel.from_dict(row.dmp), body.start, body.goal, body.duration_s, body.dt
    )
    return RolloutOut(dt=dt, positions=positions.tolist())
