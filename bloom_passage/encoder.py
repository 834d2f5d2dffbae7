"""Video files people can play: frames streamed to ffmpeg (the binary in the imageio-ffmpeg
wheel, through its frame writer), one frame sent at a time, into a temporary file beside the
output (a symlink's target), renamed when the encoder has finished: an error or Ctrl-C
leaves nothing under the final name. A FIFO or a character device is written by ffmpeg
directly, never replaced (images.destination, the rule of every output). The `video` command
(commands/video.py) plans what to encode.

Formats, chosen by the output's extension (FORMATS):
  .mp4   H.264 (libx264), yuv420p, BT.709, moov atom first: plays in browsers and phones
  .webm  VP9 (libvpx-vp9), yuv420p, BT.709, constant quality
  .gif   a palette per frame from the frame itself (so frames stream: a global palette
         would need the whole film first), ordered dither (stable from frame to frame)
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from .images import destination
from .progress import progress

FPS_RANGE = (1.0, 1000.0)  # what the containers are asked to hold (a rational of the fps)
MIN_GIF_DELAY = 2  # hundredths; browsers play shorter delays as 0.1 s

# BT.709 matrix, limited range, and the tags that say so (setparams: the stream is tagged
# from the frames), so that players do not guess.
BT709 = [
    "-vf",
    "scale=out_color_matrix=bt709:out_range=tv,setparams=colorspace=bt709:color_primaries=bt709:color_trc=bt709",
]
# A palette per frame from the frame's own colours; Bayer dither stays put from frame to
# frame where error diffusion would crawl, and it compresses better.
GIF_FILTER = (
    "split[frame][copy];[copy]palettegen=stats_mode=single:reserve_transparent=0[palette];"
    "[frame][palette]paletteuse=new=1:dither=bayer:bayer_scale=3"
)


@dataclass(frozen=True)
class Format:
    label: str  # what the summary line calls it
    codec: str
    pixelformat: str
    even_sides: bool  # yuv420p: chroma is one sample per 2x2 pixels
    crf_range: tuple[int, int] | None  # the encoder's constant-quality scale
    default_crf: int | None
    muxer: str

    def output_params(self, crf: int | None, loop: bool) -> list[str]:
        if self.codec == "libx264":
            return [*BT709, "-crf", str(crf), "-preset", "medium", "-movflags", "+faststart"]
        if self.codec == "libvpx-vp9":
            return [*BT709, "-crf", str(crf), "-b:v", "0", "-row-mt", "1"]
        return ["-vf", GIF_FILTER, "-loop", "0" if loop else "-1"]


FORMATS = {
    # crf 18: the usual "visually lossless" H.264 point. VP9 at crf 30 gives a file of about
    # the same size with a higher SSIM against the PNGs (96x54: 10 KB, 0.951 vs 9 KB, 0.929).
    ".mp4": Format("H.264 yuv420p", "libx264", "yuv420p", True, (0, 51), 18, "mp4"),
    ".webm": Format("VP9 yuv420p", "libvpx-vp9", "yuv420p", True, (0, 63), 30, "webm"),
    ".gif": Format("GIF", "gif", "pal8", False, None, None, "gif"),
}


@dataclass(frozen=True)
class Encoding:
    """What the encoder writes: the file, its format, and the frames' count, rate and size."""

    out: Path
    fmt: Format
    count: int
    fps: float
    width: int
    height: int
    crf: int | None = None
    loop: bool = True
    pad: tuple[int, int] = (0, 0)  # columns, rows added at the right and bottom

    @property
    def size(self) -> tuple[int, int]:
        return self.width + self.pad[0], self.height + self.pad[1]


def gif_fps_ok(fps: float) -> bool:
    """Whether a GIF can hold `fps`: its frame delays are whole hundredths of at least MIN_GIF_DELAY."""
    delay = 100.0 / fps
    return abs(delay - round(delay)) < 1e-6 and round(delay) >= MIN_GIF_DELAY


def _padded(image: np.ndarray, pad: tuple[int, int]) -> np.ndarray:
    if pad == (0, 0):
        return image
    return np.pad(image, ((0, pad[1]), (0, pad[0]), (0, 0)), mode="edge")


class EncoderError(OSError):
    """ffmpeg refused or failed; one line."""


class _Abandon(BaseException):
    """Thrown into the encoder to make imageio-ffmpeg kill ffmpeg instead of waiting for it."""


def _encoder_failure(job: Encoding, exc: Exception) -> EncoderError:
    text = str(exc).strip()
    return EncoderError(
        f"ffmpeg could not write {job.out.name}: {text.splitlines()[0] if text else type(exc).__name__}"
    )


def _open_encoder(path: Path, job: Encoding):
    """imageio-ffmpeg's frame writer (the generator imageio's own ffmpeg writer wraps; used
    directly because imageio picks its plugin by file extension and its ffmpeg plugin does not
    take .gif). The muxer is named, so the temporary file's name does not matter."""
    import imageio_ffmpeg

    encoder = imageio_ffmpeg.write_frames(
        str(path),
        job.size,
        pix_fmt_in="rgb24",
        pix_fmt_out=job.fmt.pixelformat,
        fps=Fraction(job.fps).limit_denominator(1001),
        quality=None,
        codec=job.fmt.codec,
        macro_block_size=1,  # never let the writer rescale; sizes are ours
        ffmpeg_log_level="error",
        output_params=[*job.fmt.output_params(job.crf, job.loop), "-f", job.fmt.muxer],
    )
    encoder.send(None)  # starts ffmpeg
    return encoder


def _temporary_beside(out: Path) -> Path:
    """An empty file in out's folder, with the permissions a new file there would get."""
    out.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=f".partial{out.suffix}", dir=out.parent)
    os.close(handle)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(name, 0o666 & ~umask)  # mkstemp makes it 0600
    return Path(name)


def encode(job: Encoding, images, *, desc: str | None = "video") -> int:
    """Stream `images` to ffmpeg into a temporary file beside job.out (a symlink's target),
    renamed over it once ffmpeg has finished, or into a FIFO or a character device directly
    (images.destination); returns the number of frames. The file is made only once the
    first frame exists (so a GL or shader failure touches nothing), and on any error or
    interrupt ffmpeg is killed and the temporary file removed. desc: a progress over the
    frames encoded (None: none)."""
    temporary = encoder = None
    written = 0
    target, in_place = destination(job.out)
    try:
        for image in images if desc is None else progress(images, job.count, desc, unit="frame", percent=True):
            image = np.ascontiguousarray(_padded(image, job.pad))
            if encoder is None:
                temporary = None if in_place else _temporary_beside(target)
                try:
                    encoder = _open_encoder(target if in_place else temporary, job)
                except (OSError, RuntimeError) as exc:
                    raise _encoder_failure(job, exc) from None
            try:
                encoder.send(image)
            except (OSError, RuntimeError) as exc:
                raise _encoder_failure(job, exc) from None
            written += 1
        if written != job.count:
            raise EncoderError(f"the frame source gave {written} frames, {job.count} were planned")
        finishing, encoder = encoder, None
        finishing.close()  # ffmpeg flushes and writes the index, we wait
        if in_place:
            return written
        if temporary.stat().st_size == 0:
            raise EncoderError(f"ffmpeg wrote nothing for {job.out.name}")
        os.replace(temporary, target)
    finally:
        if encoder is not None:
            try:
                encoder.throw(_Abandon)
            except _Abandon:
                pass
        if temporary is not None:
            temporary.unlink(missing_ok=True)
    return written
