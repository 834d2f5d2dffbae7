"""`bloom-passage`: render, serve and measure the cavern from the command line."""

from __future__ import annotations

import sys
from pathlib import Path

from . import sequence, server, video
from .cliutil import OneLineParser, add_state_arguments, positive_float, positive_int, progress, state_from_args
from .diagnostics import budget, flicker, steps, sweep

# Subcommands that live in their own modules; each has register(subparsers) and sets `func`.
MODULE_COMMANDS = (server, video, flicker, steps, budget, sweep)


def _save_png(image, path: Path) -> None:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image).save(path)


def run_render(args) -> int:
    from .renderer import Renderer

    state = state_from_args(args)
    renderer = Renderer()
    if args.frames is None:
        if args.out_dir is not None:
            raise ValueError("--out-dir needs --frames N")
        out = Path(args.out)
        _save_png(renderer.render(state), out)
        print(f"wrote {out} ({state.width}x{state.height}, z={state.z:g}, seed={state.seed})")
        return 0
    if args.out_dir is None:
        raise ValueError("--frames needs --out-dir DIR")
    out_dir = Path(args.out_dir)
    images = sequence.frames(state, args.frames, args.fps, renderer=renderer)
    for index, image in enumerate(progress(images, args.frames, "render")):
        _save_png(image, out_dir / f"frame_{index:04d}.png")
    print(f"wrote {args.frames} frames to {out_dir} ({state.width}x{state.height}, "
          f"dt=1/{args.fps:g} s, speed={state.speed:g} m/s)")
    return 0


def build_parser() -> OneLineParser:
    parser = OneLineParser(prog="bloom-passage", description=__doc__)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True

    render = sub.add_parser("render", help="render a frame (or a fixed-clock sequence) to PNG")
    add_state_arguments(render)
    render.add_argument("--out", default="frame.png", help="output PNG (default frame.png)")
    render.add_argument("--frames", type=positive_int, help="render N frames on a fixed clock")
    render.add_argument("--fps", type=positive_float, default=60.0,
                        help="sequence clock: time = frame/fps, z advances speed/fps (default 60)")
    render.add_argument("--out-dir", help="folder for a sequence's frame_NNNN.png files")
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
