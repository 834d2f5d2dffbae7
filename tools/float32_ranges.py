"""Where float32 stops rendering the scene: python tools/float32_ranges.py [--width 96 --height 54]

The shader holds the camera's travel coordinate z, the wind clock and the gaze in float32,
and every sample point in world coordinates, so their spacing grows with the value: 0.49 mm
at z = 4096 m, 7.8 mm (a petal sheet's thickness) at 65536 m. No low coordinate has the same
local geometry to compare with, so each value is judged by the same view moved a little:

- z: 9 frames with the camera 0.85 mm further each (0.82 m/s at 1/960 s, the finest clock the
  flicker sweep runs), the wind clock fixed, at three nearby z per magnitude;
- time: 9 frames 1/960 s apart at z 6 (a flower in the wind), the camera fixed;
- gaze: one frame per value, looking along the path's right-hand axis;
- the page's flight: 9 frames at 1/60 s and 0.5 m/s, z and the clock moving together, at
  the z and time a session reaches after z / 0.5 seconds (what a long session would show
  if the page did not wrap both).

For a sequence it prints the flicker metrics (popPct, d2/d1: about 1 for smooth motion at these
step sizes, 2.29 for a value that moves only every few frames) and how many consecutive frames
came out identical (0 while every step of the value reaches the image). FrameState's ranges
(bloom_passage/state.py) are read off these tables.
"""

import argparse
import itertools

import numpy as np

from bloom_passage.diagnostics.metrics import FlickerAccumulator, luminance
from bloom_passage.renderer import Renderer
from bloom_passage.state import DEFAULT_SPEED, FrameState

Z_VALUES = (6.0, 1024.0, 2048.0, 4096.0, 6000.0, 8192.0, 16384.0, 65536.0, 262144.0)
Z_OFFSETS = (0.0, 3.7, 11.3)
TIME_VALUES = (0.0, 1024.0, 4096.0, 8192.0, 16384.0, 65536.0, 262144.0)
GAZE_VALUES = (0.0, 2.5, 100.0, 1e5, 1e12, 1e19, 1e20)
PAGE_Z_VALUES = (6.0, 4096.0, 16384.0, 65536.0, 262144.0)
PAGE_SPEED, PAGE_FPS = 0.5, 60.0
FRAMES = 9
Z_STEP = DEFAULT_SPEED / 960  # m per frame, at the page's speed
TIME_STEP = 1.0 / 960  # s per frame


def sequence(renderer, states):
    acc = FlickerAccumulator()
    images = [render_unchecked(renderer, state) for state in states]
    for image in images:
        acc.add(luminance(image))
    identical = sum(np.array_equal(a, b) for a, b in itertools.pairwise(images))
    return acc.result(), identical


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=96)
    parser.add_argument("--height", type=int, default=54)
    args = parser.parse_args()
    renderer = Renderer()
    size = dict(width=args.width, height=args.height)

    print(f"z: {FRAMES} frames {args.width}x{args.height}, camera {1000 * Z_STEP:.2f} mm further each, time 0")
    print("        z | spacing mm | popPct  d2/d1 | identical pairs")
    for z in Z_VALUES:
        for offset in Z_OFFSETS:
            z0 = z + offset
            result, identical = sequence(renderer, [FrameState(z=z0 + k * Z_STEP, **size) for k in range(FRAMES)])
            print(
                f"{z0:9g} | {1000 * float(np.spacing(np.float32(z0))):10.3f} | {result.pop_pct:5.2f}%  "
                f"{result.ratio:5.2f} | {identical}/{FRAMES - 1}"
            )

    print(f"\ntime: {FRAMES} frames {args.width}x{args.height}, 1/960 s apart, z 6")
    print("     time | spacing ms | popPct  d2/d1 | identical pairs")
    for t in TIME_VALUES:
        result, identical = sequence(
            renderer, [FrameState(z=6.0, time=t + k * TIME_STEP, **size) for k in range(FRAMES)]
        )
        print(
            f"{t:9g} | {1000 * float(np.spacing(np.float32(t))):10.4f} | {result.pop_pct:5.2f}%  "
            f"{result.ratio:5.2f} | {identical}/{FRAMES - 1}"
        )

    print(
        f"\nthe page's flight unwrapped: {FRAMES} frames {args.width}x{args.height}, {PAGE_SPEED} m/s at "
        f"1/{PAGE_FPS:g} s, time = z / {PAGE_SPEED}"
    )
    print("        z |   session | popPct  d2/d1 | identical pairs")
    for z in PAGE_Z_VALUES:
        start = FrameState(z=z, time=z / PAGE_SPEED, speed=PAGE_SPEED, **size)
        result, identical = sequence(renderer, [start.advanced(k, PAGE_FPS) for k in range(FRAMES)])
        print(
            f"{z:9g} | {z / PAGE_SPEED / 3600:7.1f} h | {result.pop_pct:5.2f}%  {result.ratio:5.2f} | "
            f"{identical}/{FRAMES - 1}"
        )

    print(f"\ngaze (gx, 0) at z 6, {args.width}x{args.height}: mean and spread of luminance")
    for g in GAZE_VALUES:
        image = render_unchecked(renderer, FrameState(z=6.0, gaze=(g, 0.0), **size))
        lum = luminance(image)
        print(f"{g:9g} m | mean {lum.mean():6.1f}  std {lum.std():5.1f}")
    return 0


def render_unchecked(renderer, state):
    """A frame without FrameState.validate, which refuses the values measured here beyond
    its ranges: the same program and uniforms, one draw."""
    from bloom_passage.gl import get_context
    from bloom_passage.programs import get_program, set_uniforms

    prog = get_program("render", renderer.defines)
    set_uniforms(prog, state.uniforms())
    ctx = get_context()
    fbo, _ = renderer._framebuffer(state.width, state.height, False)
    fbo.use()
    fbo.viewport = (0, 0, state.width, state.height)
    vao = ctx.vertex_array(prog, [])
    vao.render(vertices=3)
    ctx.finish()
    vao.release()
    return renderer._image(fbo, state)


if __name__ == "__main__":
    raise SystemExit(main())
