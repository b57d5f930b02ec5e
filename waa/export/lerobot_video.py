"""One MP4 per camera holding every episode's frames back to back (LeRobotDataset v3.0 videos).

Encoded as lerobot encodes by default (``libsvtav1``, ``yuv420p``, a keyframe every 2 frames,
CRF 30, preset 12) so that its decoders seek the same way; frame ``i`` of the file has the
presentation time ``i / fps`` exactly, which is how an episode's ``from_timestamp`` finds its frames.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from waa.export.errors import ExportError
from waa.export.sched import kept_scheduling


@dataclass(frozen=True)
class VideoConfig:
    """How the videos are encoded.

    Attributes:
        codec: ``libsvtav1`` (lerobot's default, AV1) or ``h264``.
        crf: Constant rate factor (lower: better and larger).
        gop: Frames from one keyframe to the next (small: fast random access for training).
        preset: SVT-AV1 speed preset (0 slowest .. 13 fastest).
    """

    codec: str = "libsvtav1"
    crf: int = 30
    gop: int = 2
    preset: int = 12

    def __post_init__(self) -> None:
        if self.codec not in ("libsvtav1", "h264"):
            raise ExportError(f"video codec must be libsvtav1 or h264, got {self.codec!r}")


def _av() -> Any:
    os.environ.setdefault("SVT_LOG", "1")  # SVT-AV1 prints its banner and settings to stderr otherwise
    try:
        import av
    except ImportError as e:
        raise ExportError(
            f"{e}; the export formats are an optional extra: .venv/bin/pip install -c requirements.lock -e '.[export]'"
        ) from None
    return av


class VideoWriter:
    """Appends frames of one camera to one MP4 file.

    Args:
        path: The ``.mp4`` to write (its folder is made).
        fps: Frames per second.
        size: Edge of the square frames (px).
        config: Encoder settings.
    """

    def __init__(self, path: Path, fps: int, size: int, config: VideoConfig = VideoConfig()) -> None:
        av = _av()
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.frames = 0
        with kept_scheduling():
            self._container = av.open(str(path), "w")
        options = {"g": str(config.gop), "crf": str(config.crf)}
        if config.codec == "libsvtav1":
            options["preset"] = str(config.preset)
        with kept_scheduling():
            self._stream = self._container.add_stream(config.codec, rate=fps, options=options)
        self._stream.width = self._stream.height = size
        self._stream.pix_fmt = "yuv420p"
        self._time_base = Fraction(1, fps)
        self._av = av

    def add(self, rgb: NDArray[np.uint8]) -> None:
        """Append one (H, W, 3) frame."""
        frame = self._av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb), format="rgb24").reformat(format="yuv420p")
        frame.pts = self.frames
        frame.time_base = self._time_base
        with kept_scheduling():  # the encoder opens at the first frame and raises this thread's priority
            for packet in self._stream.encode(frame):
                self._container.mux(packet)
        self.frames += 1

    def close(self) -> None:
        """Flush the encoder and finish the file."""
        with kept_scheduling():
            for packet in self._stream.encode():
                self._container.mux(packet)
            self._container.close()


def video_info(path: Path) -> dict[str, Any]:
    """The ``info`` of a video feature in ``meta/info.json`` (the fields lerobot's ``get_video_info`` reads)."""
    av = _av()
    with av.open(str(path)) as f:
        s = f.streams.video[0]
        return {
            "video.height": s.height,
            "video.width": s.width,
            "video.codec": s.codec_context.codec.canonical_name,
            "video.pix_fmt": s.pix_fmt,
            "video.is_depth_map": False,
            "video.fps": int(s.base_rate),
            "video.channels": 3,
            "has_audio": bool(f.streams.audio),
        }
