"""What the executor gets from perception and from the simulator: scenes and callables."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vsl_sp.perception.camera import CameraModel
from vsl_sp.symbols import Zone
from vsl_sp.table_line import TableLine


@dataclass(frozen=True)
class PerceivedObject:
    """What the executor needs from perception about one object.

    Attributes
    ----------
    color
        Colour name.
    table
        Centre on the table plane, world ``(x, y)`` metres.
    zone
        Perceived zone, ``None`` when straddling the line.
    """

    color: str
    table: tuple[float, float]
    zone: Zone | None


@dataclass(frozen=True)
class PerceivedScene:
    """One perceived image: the objects and the borderline on the table plane."""

    objects: tuple[PerceivedObject, ...]
    line: TableLine


PerceiveFn = Callable[[NDArray[np.uint8], CameraModel], PerceivedScene]
"""Image and camera model to a :class:`PerceivedScene`."""

GroundTruthFn = Callable[[], Sequence[tuple[str, Zone | None]]]
"""``(colour, zone)`` of every cube from the simulator (``None`` when on the line)."""

ObservationHook = Callable[[NDArray[np.uint8], PerceivedScene], None]
"""Called with every checked image and what was perceived in it."""


def perceive_with_vsl(image: NDArray[np.uint8], camera: CameraModel) -> PerceivedScene:
    """Default :data:`PerceiveFn`: :func:`vsl_sp.perception.perceive_scene` with the camera model.

    Raises
    ------
    PerceptionError
        No borderline, unusable image...
    """
    from vsl_sp.perception import perceive_scene
    from vsl_sp.perception.rectify import borderline_on_table

    obs = perceive_scene(image, camera)
    line = borderline_on_table(obs.borderline, camera)
    objects = tuple(
        PerceivedObject(o.color, (float(o.table[0]), float(o.table[1])), o.zone)
        for o in obs.objects
        if o.table is not None
    )
    return PerceivedScene(objects, line)
