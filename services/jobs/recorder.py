"""Video of an execution: the perceiving camera, rendered beside the simulation.

The simulation thread only copies the joint positions (``qpos``, about a
hundred floats) every ``1 / fps`` seconds of robot time; a recorder thread
puts each copy into a private ``MjData``, renders it with its own renderer
(its own EGL context) and encodes it. Rendering therefore overlaps the
simulation instead of stalling it, and :meth:`VideoRecorder.close` waits for
the frames still queued. The video plays at ``fps`` frames per second of
robot time.

Formats: MP4 (H.264, ``yuv420p``, ``+faststart``) through PyAV when its
FFmpeg has an H.264 encoder; otherwise an animated WebP through Pillow
(frames kept in memory until :meth:`close`, at most ``max_frames``).
"""

from __future__ import annotations

import contextlib
import copy
import logging
import os
import queue
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from services.settings import H264_ENCODERS

log = logging.getLogger("services.jobs")

#: How much nicer than its process the recorder thread is (Linux threads have their
#: own niceness): the simulation thread goes first, the recorder renders with what is
#: left and catches up at the end.
RECORDER_NICENESS = 5

#: Media type of each video format the service writes.
VIDEO_MEDIA_TYPES: dict[str, str] = {"mp4": "video/mp4", "webp": "image/webp"}


def h264_encoder(candidates: Sequence[str] = H264_ENCODERS) -> str | None:
    """The first of ``candidates`` PyAV offers, or ``None`` (no PyAV, or none of them).

    >>> h264_encoder(["no-such-encoder"]) is None
    True
    """
    try:
        import av
    except ImportError:
        return None
    available = set(av.codec.codecs_available)
    return next((c for c in candidates if c in available), None)


@dataclass(frozen=True)
class VideoInfo:
    """What was written: file name (relative to the execution's directory) and its frames."""

    file: str
    format: str
    frames: int
    fps: int
    width: int
    height: int
    codec: str

    def as_json(self) -> dict[str, Any]:
        """The info as stored JSON."""
        return {
            "file": self.file,
            "format": self.format,
            "media_type": VIDEO_MEDIA_TYPES[self.format],
            "frames": self.frames,
            "fps": self.fps,
            "width": self.width,
            "height": self.height,
            "codec": self.codec,
        }


class _Encoder:
    """Frames (RGB, H x W x 3) to a file: H.264 MP4 or animated WebP."""

    def __init__(self, directory: Path, fps: int, width: int, height: int, codec: str | None):
        self.fps, self.width, self.height = fps, width, height
        self.codec = codec
        self.frames = 0
        self._pending: list[Any] = []
        if codec is not None:
            import av

            self.path = directory / "video.mp4"
            self._container: Any = av.open(
                str(self.path), mode="w", options={"movflags": "+faststart"}
            )
            stream: Any = self._container.add_stream(codec, rate=fps)
            stream.width, stream.height, stream.pix_fmt = width, height, "yuv420p"
            if codec == "libx264":
                stream.options = {"preset": "ultrafast", "crf": "26"}
            self._stream = stream
        else:
            self.path = directory / "video.webp"

    def add(self, image: NDArray[np.uint8]) -> None:
        self.frames += 1
        if self.codec is None:
            from PIL import Image

            self._pending.append(Image.fromarray(image))
            return
        import av

        frame = av.VideoFrame.from_ndarray(image, format="rgb24")
        for packet in self._stream.encode(frame):
            self._container.mux(packet)

    def close(self) -> VideoInfo:
        if self.codec is None:
            from PIL import Image

            if self._pending:
                first, *rest = self._pending
                first.save(
                    self.path,
                    format="WEBP",
                    save_all=True,
                    append_images=rest,
                    duration=round(1000 / self.fps),
                    loop=0,
                    quality=70,
                )
                with Image.open(self.path) as written:  # identical frames are merged
                    self.frames = int(getattr(written, "n_frames", 1))
            fmt, codec = "webp", "webp"
        else:
            for packet in self._stream.encode():
                self._container.mux(packet)
            self._container.close()
            fmt, codec = "mp4", "h264"
        return VideoInfo(self.path.name, fmt, self.frames, self.fps, self.width, self.height, codec)


class VideoRecorder:
    """Records one camera of a MuJoCo world while it is simulated.

    Create it on the simulation thread, call :meth:`tick` after every control
    step (it keeps one state per ``1 / fps`` s of simulated time) and
    :meth:`close` at the end (on any thread).

    Parameters
    ----------
    model, data
        The world being simulated (``data`` is only read, by :meth:`tick`).
    camera
        Camera name.
    directory
        Where ``video.mp4`` (or ``video.webp``) is written.
    fps
        Frames per second of simulated time (and of the video).
    width, height
        Frame size in pixels (even numbers for H.264).
    codec
        H.264 encoder name, ``None`` for the WebP fallback; default
        :func:`h264_encoder`.
    max_frames
        Frames beyond this are not recorded (bounds the WebP fallback's memory).
    """

    def __init__(
        self,
        model: Any,
        data: Any,
        camera: str,
        directory: Path,
        *,
        fps: int = 10,
        width: int = 320,
        height: int = 240,
        codec: str | None = "auto",
        max_frames: int = 6000,
    ) -> None:
        # A copy of the model without multisampling (half the software rendering time);
        # the copy also keeps the recorder's renderer independent of the perceiving one.
        self.model = copy.copy(model)
        self.model.vis.quality.offsamples = 0
        self.data, self.camera = data, camera
        self.fps = int(fps)
        self.width, self.height = int(width), int(height)
        self.max_frames = int(max_frames)
        self.codec = h264_encoder() if codec == "auto" else codec
        directory.mkdir(parents=True, exist_ok=True)
        self.directory = directory
        self._period = 1.0 / self.fps
        self._next_t = float(data.time)
        self._queued = 0
        self._states: queue.SimpleQueue[NDArray[np.float64] | None] = queue.SimpleQueue()
        self._info: VideoInfo | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="video-recorder", daemon=True)
        self._thread.start()
        self.tick(force=True)

    def tick(self, force: bool = False) -> None:
        """Keep the current state if ``1 / fps`` s of simulated time passed since the last."""
        t = float(self.data.time)
        if (force or t + 1e-9 >= self._next_t) and self._queued < self.max_frames:
            self._states.put(np.array(self.data.qpos, dtype=np.float64, copy=True))
            self._queued += 1
            self._next_t = max(self._next_t + self._period, t + 0.5 * self._period)

    def close(self, timeout_s: float = 300.0) -> VideoInfo | None:
        """Render what is still queued, finish the file; its info (``None`` if it failed)."""
        if self._thread.is_alive():
            self._states.put(None)
            self._thread.join(timeout_s)
        if self._error is not None:
            log.warning("video recording failed: %s", self._error)
        return self._info

    def _run(self) -> None:
        import mujoco

        renderer: Any = None
        ended = False
        with contextlib.suppress(OSError):  # render with the CPU the simulation leaves
            tid = threading.get_native_id()
            nice = min(19, os.getpriority(os.PRIO_PROCESS, tid) + RECORDER_NICENESS)
            os.setpriority(os.PRIO_PROCESS, tid, nice)
        try:
            encoder = _Encoder(self.directory, self.fps, self.width, self.height, self.codec)
            data = mujoco.MjData(self.model)
            renderer = mujoco.Renderer(self.model, self.height, self.width)
            while (qpos := self._states.get()) is not None:
                data.qpos[:] = qpos
                mujoco.mj_forward(self.model, data)
                renderer.update_scene(data, camera=self.camera)
                encoder.add(np.asarray(renderer.render(), dtype=np.uint8))
            ended = True
            self._info = encoder.close()
        except BaseException as exc:  # recorded and reported by close(); never kills the job
            self._error = exc
            while not ended and self._states.get() is not None:  # drain until close()
                pass
        finally:
            if renderer is not None:
                renderer.close()


__all__ = ["H264_ENCODERS", "VIDEO_MEDIA_TYPES", "VideoInfo", "VideoRecorder", "h264_encoder"]
