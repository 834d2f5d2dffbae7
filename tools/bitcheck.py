"""Are two shader folders' frames bit-identical? Renders the same set of frames and probe
queries with each folder (BLOOM_PASSAGE_SHADER_DIR) in its own process and compares every
array exactly (np.array_equal).

    python tools/bitcheck.py                       # /work/main/shaders against ./shaders
    python tools/bitcheck.py --reference DIR --candidate DIR [--size 64x36]

What it renders: the raw frame (and the debug target) at z 6, 17.3 and 31 with seeds 1 and
7; the temporal pipeline in flight (six frames on the fixed clock from z 6 and z 31, each
frame's display and its motion target); held frames (camera and clock held, eight frames);
a film frame (its instants use subpixel offsets); and probe outputs of every mode (scene
points around the camera, releases, nearest, bloom, cells, camera, width, ring, shape,
aces, disc, ign, halton, constants). Exit 0 when all are identical, 1 otherwise (naming each).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

FPS = 30.0


def capture(width: int, height: int) -> dict[str, np.ndarray]:
    from dataclasses import replace

    from bloom_passage.pipeline import Pipeline, still_frames
    from bloom_passage.probe import Probe
    from bloom_passage.renderer import Renderer
    from bloom_passage.sequence import film_frame, on_clock
    from bloom_passage.state import DEFAULT_FAR, DEFAULT_NEAR, FrameState

    out: dict[str, np.ndarray] = {}
    base = FrameState(width=width, height=height)
    renderer = Renderer()
    for seed in (1, 7):
        for z in (6.0, 17.3, 31.0):
            state = replace(base, z=z, seed=seed, time=1.25)
            out[f"raw/s{seed}/z{z}"] = renderer.render(state)
            image, debug = renderer.render_debug(state)
            out[f"debug/s{seed}/z{z}/image"] = image
            for name, values in vars(debug).items():
                if isinstance(values, np.ndarray):
                    out[f"debug/s{seed}/z{z}/{name}"] = values
    for z in (6.0, 31.0):
        pipeline = Pipeline("temporal")
        for k in range(6):
            out[f"flight/z{z}/{k}"] = pipeline.render(on_clock(replace(base, z=z), k, FPS))
            out[f"flight/z{z}/{k}/motion"] = pipeline.read("motion")
    held = list(still_frames(Pipeline("temporal"), replace(base, z=17.3, time=2.0), 8))
    for k, image in enumerate(held):
        out[f"held/{k}"] = image
    out["film/z6/k3"] = film_frame(renderer, replace(base, z=6.0), 3, FPS, instants=4, supersample=2)

    rng = np.random.default_rng(5)
    for seed in (1, 7):
        probe = Probe(replace(base, z=6.0, seed=seed), detail_shell=0.01)
        cams = probe.camera([6.0, 17.3, 31.0])
        origins = cams["origin"]
        points = np.concatenate([o + rng.normal(0.0, 1.2, (4000, 3)) + np.array([0, 0, 2.0]) for o in origins])
        # points near flower heads too: the cells' centres plus a small scatter
        cells = probe.cells(np.repeat(np.arange(0, 14), 6), np.tile(np.arange(6), 14))
        heads = np.repeat(cells["center"], 60, axis=0) + rng.normal(0.0, 0.12, (len(cells["center"]) * 60, 3))
        queries = {
            "scene": probe.scene(np.concatenate([points, heads])),
            "release": probe.releases(np.linspace(0, 1, 101)),
            "nearest": probe.nearest(rng.uniform(-0.1, 0.5, (2000, 2)), rng.uniform(0, 1, 2000), ring=2),
            "bloom": probe.bloom(np.linspace(0, 14, 200), 0.05, DEFAULT_NEAR, DEFAULT_FAR),
            "cell": cells,
            "camera": cams,
            "width": probe.query("width", np.linspace(0, 1, 200), 0.7, 1.05),
            "ring": probe.rings(np.arange(-5, 20)),
            "shape": probe.shapes(np.repeat(np.arange(-3, 9), 6), np.tile(np.arange(6), 12)),
            "aces": {"rgb": probe.aces(rng.uniform(0, 4, (300, 3)))},
            "disc": probe.disc(rng.uniform(-0.12, 0.12, (3000, 2)), 0.12, 0.0),
            "disc_fp": probe.disc(rng.uniform(-0.12, 0.12, (3000, 2)), 0.12, 0.004),
            "ign": {"value": probe.ign(rng.uniform(0, 500, (300, 2)))},
            "halton": {"point": probe.halton(np.arange(4096))},
            "constants": {k: np.asarray(v) for k, v in probe.constants().items()},
        }
        for mode, fields in queries.items():
            for name, values in fields.items():
                out[f"probe/s{seed}/{mode}/{name}"] = np.asarray(values)
    return out


def differing(reference: dict, candidate: dict) -> list[str]:
    """Names whose arrays are not exactly equal (shape, dtype kind and every value; NaN equals
    NaN), or that only one side has."""
    names = [
        k
        for k in reference
        if k not in candidate
        or reference[k].dtype != candidate[k].dtype
        or not np.array_equal(reference[k], candidate[k], equal_nan=reference[k].dtype.kind == "f")
    ]
    return names + [k for k in candidate if k not in reference]


def main(argv=None) -> int:
    from bloom_passage.cliutil import OneLineParser

    parser = OneLineParser(description=__doc__.split("\n\n")[0])
    root = Path(__file__).resolve().parent.parent
    parser.add_argument("--reference", default="/work/main/shaders", help="shader folder of the reference")
    parser.add_argument("--candidate", default=str(root / "shaders"), help="shader folder to compare")
    parser.add_argument("--size", default="64x36", help="frame size WxH (default 64x36)")
    parser.add_argument("--capture", help=argparse.SUPPRESS)  # internal: write one folder's arrays
    args = parser.parse_args(argv)
    try:
        width, height = (int(v) for v in args.size.lower().split("x"))
        if not (1 <= width <= 1024 and 1 <= height <= 1024):
            raise ValueError
    except ValueError:
        parser.error(f"--size must be WxH with each side 1..1024, got {args.size!r}")
    if args.capture:
        np.savez(args.capture, **capture(width, height))
        return 0
    for folder in (args.reference, args.candidate):
        if not (Path(folder) / "manifest.json").is_file():
            parser.error(f"{folder}: no manifest.json there")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, folder in (("reference", args.reference), ("candidate", args.candidate)):
            path = Path(tmp) / f"{label}.npz"
            # this checkout's package for both (a script's own folder, not the cwd, is on its path)
            env = {
                **os.environ,
                "BLOOM_PASSAGE_SHADER_DIR": str(folder),
                "PYTHONPATH": os.pathsep.join(filter(None, [str(root), os.environ.get("PYTHONPATH")])),
            }
            subprocess.run(
                [sys.executable, __file__, "--size", args.size, "--capture", str(path)], env=env, check=True, cwd=root
            )
            with np.load(path) as data:
                results[label] = {k: data[k] for k in data.files}
    ref, cand = results["reference"], results["candidate"]
    differ = differing(ref, cand)
    print(f"{len(ref)} arrays compared ({args.reference} against {args.candidate}, {args.size})")
    for k in differ:
        print(f"DIFFERS: {k}")
    print("bit-identical" if not differ else f"{len(differ)} differ")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
