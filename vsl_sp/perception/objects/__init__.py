"""Every coloured object (cube) in one image.

Objects are saturated regions on a grey (low-saturation) table: saturation
and hue do not change when the light gets brighter or dimmer, so the same
thresholds work under different lighting. Touching objects of different
palette colours are split by hue class (only between distinct hue modes, not
across a window boundary that one cube's hue happens to sit on),
same-coloured ones overlapping in an oblique view by their top faces, and
shaded side-face fragments join their cube (:mod:`vsl_sp.perception.regions`).
Objects must be clearly coloured; grey, white or black objects are not detected
(the borderline is black).
"""

from __future__ import annotations

from vsl_sp.perception.objects._find import (
    HUE_BINS,
    MAX_AREA_FRACTION,
    MAX_EXTENT_FRACTION,
    MIN_AREA_PX,
    ROI_MARGIN_PX,
    Detections,
    blob_features,
    find_objects_frame,
    motion_window,
)
from vsl_sp.perception.objects._hue import (
    CLIP_SHIFT_DEG,
    MIN_RELIABLE_FRACTION,
    MIN_SPLIT_HUE_GAP_DEG,
    RELIABLE_CLASS_FRACTION,
    SPLIT_CLASS_FRACTION,
    hue_class_groups,
    naming_hist,
    split_by_hue,
)
from vsl_sp.perception.objects._mask import (
    CLIP_VALUE,
    MIN_SATURATION,
    MIN_VALUE_FRACTION,
    TABLE_HUE_MARGIN_DEG,
    TABLE_SAT_MARGIN,
    object_mask,
    reliable_hue_mask,
)
from vsl_sp.perception.regions import (
    TOP_FACE_FRACTION,
    merge_fragments,
    split_by_top_faces,
    top_face,
)

__all__ = [
    "CLIP_SHIFT_DEG",
    "CLIP_VALUE",
    "HUE_BINS",
    "MAX_AREA_FRACTION",
    "MAX_EXTENT_FRACTION",
    "MIN_AREA_PX",
    "MIN_RELIABLE_FRACTION",
    "MIN_SATURATION",
    "MIN_SPLIT_HUE_GAP_DEG",
    "MIN_VALUE_FRACTION",
    "RELIABLE_CLASS_FRACTION",
    "ROI_MARGIN_PX",
    "SPLIT_CLASS_FRACTION",
    "TABLE_HUE_MARGIN_DEG",
    "TABLE_SAT_MARGIN",
    "TOP_FACE_FRACTION",
    "Detections",
    "blob_features",
    "find_objects_frame",
    "hue_class_groups",
    "merge_fragments",
    "motion_window",
    "naming_hist",
    "object_mask",
    "reliable_hue_mask",
    "split_by_hue",
    "split_by_top_faces",
    "top_face",
]
