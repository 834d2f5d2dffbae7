"""`bloom-passage`: render, serve and measure the cavern from the command line."""

from __future__ import annotations

import sys
from pathlib import Path

from . import sequence, server, video
from .cliutil import (OneLineParser, add_pipeline_arguments, add_state_arguments, pipeline_from_args, positive_float,
                      positive_int, progress, shutter_angle, state_from_args)
from .diagnostics import budget, flicker, steps, sweep, temporal

# Subcommands that live in their own modules; each has register(subparsers) and sets `func`.
MODULE_COMMANDS = (server, video, flicker, temporal, steps, budget, sweep)


def _save_png(image, path: Path) -> None:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image).save(path)


def run_render(args) -> int:
    from .renderer import Renderer

    state = state_from_args(args)
    choice = pipeline_from_args(args)
    fps = choice.fps or args.fps
    count = args.frames if args.frames is not None else choice.frames
    if args.out_dir is not None and count is None:
        raise ValueError("--out-dir needs --frames N")
    if args.frames is not None and args.out_dir is None:
        raise ValueError("--frames needs --out-dir DIR")
    what = "film" if args.film else choice.pipeline
    if args.film:
        images = sequence.film_frames(state, count or 1, fps, instants=args.instants, supersample=args.supersample,
                                      shutter_angle=args.shutter_angle, renderer=Renderer(defines=choice.defines))
    elif count is None:
        images = iter([sequence.single_frame(state, fps, pipeline=choice.pipeline, defines=choice.defines,
                                             warmup=args.warmup, still=choice.still)])
    else:
        images = sequence.frames(state, count, fps, pipeline=choice.pipeline, defines=choice.defines)
    if args.out_dir is None:
        # one frame: a --state with the page's frames=N shows the last of its N frames
        image = None
        for image in progress(images, count or 1, what):
            pass
        out = Path(args.out)
        _save_png(image, out)
        print(f"wrote {out} ({state.width}x{state.height}, z={state.z:g}, seed={state.seed}, {what})")
        return 0
    out_dir = Path(args.out_dir)
    for index, image in enumerate(progress(images, count, what)):
        _save_png(image, out_dir / f"frame_{index:04d}.png")
    print(f"wrote {count} frames to {out_dir} ({state.width}x{state.height}, "
          f"dt=1/{fps:g} s, speed={state.speed:g} m/s, {what})")
    return 0


def build_parser() -> OneLineParser:
    parser = OneLineParser(prog="bloom-passage", description=__doc__)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True

    render = sub.add_parser("render", help="render a frame (or a fixed-clock sequence) to PNG")
    add_state_arguments(render)
    add_pipeline_arguments(render)
    render.add_argument("--out", default="frame.png", help="output PNG (default frame.png)")
    render.add_argument("--frames", type=positive_int, help="render N frames on a fixed clock")
    render.add_argument("--fps", type=positive_float, default=60.0,
                        help="sequence clock: time = frame/fps, z advances speed/fps (default 60)")
    render.add_argument("--out-dir", help="folder for a sequence's frame_NNNN.png files")
    film = render.add_argument_group("film: the offline reference (each frame integrates its interval, supersampled)")
    film.add_argument("--film", action="store_true", help="render the film instead of a pipeline")
    film.add_argument("--instants", type=positive_int, default=sequence.FILM_INSTANTS,
                      help=f"stratified instants per frame interval (default {sequence.FILM_INSTANTS})")
    film.add_argument("--supersample", type=positive_int, default=sequence.FILM_SUPERSAMPLE,
                      help=f"S x S samples per pixel, box-filtered (default {sequence.FILM_SUPERSAMPLE})")
    film.add_argument("--shutter-angle", type=shutter_angle, default=sequence.FILM_SHUTTER_ANGLE,
                      help="open part of the frame interval, degrees, centred on the frame (default 360)")
    render.set_defaults(func=run_render)

    for module in MODULE_COMMANDS:
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from .assembly import ShaderCompileError
    from .gl import GLUnavailable

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:
        sys.stderr.write(f"bloom-passage {args.command}: error: {exc}\n")
        return 2
    except ShaderCompileError as exc:
        sys.stderr.write(f"bloom-passage {args.command}: shader error: {exc}\n")
        return 1
    except GLUnavailable as exc:
        sys.stderr.write(f"bloom-passage {args.command}: {exc}\n")
        return 1
    except OSError as exc:
        sys.stderr.write(f"bloom-passage {args.command}: error: {exc}\n")
        return 1
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
