"""`bloom-passage`: render, serve and measure the cavern from the command line."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import traceback
from pathlib import Path

from . import parallel, sequence, server, version
from .assembly import ShaderCompileError
from .cliutil import (
    OneLineParser,
    add_cluster_arguments,
    add_film_arguments,
    add_pipeline_arguments,
    add_state_arguments,
    add_verbose_argument,
    backend_from_args,
    film_from_args,
    option_error,
    output_folder,
    pipeline_from_args,
    png_path,
    positive_float,
    positive_int,
    refuse_with_film,
    state_from_args,
    warmup_from_args,
)
from .cliutil.outputs import STDOUT_OPTION
from .commands import botany, budget, check, flicker, steps, sweep, temporal, video
from .gl import GLUnavailable
from .images import data_on_stdout, save_png
from .renderer import Renderer
from .resources import ShaderFolderError
from .state import FieldError

# Subcommands that live in their own modules; each has register(subparsers) and sets `func`.
MODULE_COMMANDS = (server, video, flicker, temporal, steps, budget, sweep, botany, check)
DEFAULT_OUT = "frame.png"


def run_render(args) -> int:
    if args.out_dir is None and args.out is None:
        try:  # the default output is checked before the work, as a given one
            args.out = png_path(DEFAULT_OUT)
        except argparse.ArgumentTypeError as exc:
            raise ValueError(f"--out {DEFAULT_OUT} (the default): {exc}") from None
    refuse_with_film(args)
    state = state_from_args(args)
    choice = pipeline_from_args(args)
    fps = choice.fps or args.fps
    count = args.frames if args.frames is not None else choice.frames
    if args.out_dir is not None and count is None:
        raise ValueError("--out-dir needs --frames N")
    if args.frames is not None and args.out_dir is None:
        raise ValueError("--frames needs --out-dir DIR")
    if args.out_dir is not None and args.out is not None:
        raise ValueError("--out names a single frame; a sequence's frames go to --out-dir")
    if args.ray is not None and not args.film and count is None:
        raise ValueError(
            "--ray renders a film (--film) or a sequence (--frames N); a single pipeline frame renders here"
        )
    what = "film" if args.film else choice.pipeline
    if choice.scale != 1 and not args.film:
        if args.ray is not None:
            raise ValueError("--ray: a --state with scale= below 1 renders here (leave out --ray)")
        what += f" at scale {choice.scale:g}"
    with backend_from_args(args) as runner:
        # Each source checks its whole sequence (warm-up included) before its first render.
        if args.film:
            images = parallel.film_frames(
                state, count or 1, fps, film_from_args(args, state), runner=runner, desc="render"
            )
        elif count is None and choice.pipeline == "raw" and choice.scale == 1:
            images = iter([Renderer(defines=choice.defines, progress=True).render(state.validate())])
        elif count is None:
            images = iter(
                [
                    sequence.single_frame(
                        state,
                        fps,
                        pipeline=choice.pipeline,
                        defines=choice.defines,
                        warmup=warmup_from_args(args),
                        still=choice.still,
                        progress=True,
                        scale=choice.scale,
                    )
                ]
            )
        else:
            images = parallel.frames(
                state,
                count,
                fps,
                pipeline=choice.pipeline,
                defines=choice.defines,
                runner=runner,
                desc="render",
                scale=choice.scale,
            )
        return _write_frames(args, state, images, count, fps, what)


def _write_frames(args, state, images, count, fps: float, what: str) -> int:
    """The frame (the last of a --state's frames=N) to --out, or a sequence to --out-dir."""
    if args.out_dir is None:
        # one frame: a --state with the page's frames=N shows the last of its N frames
        *_, image = images
        path = save_png(image, args.out)
        print(f"wrote {path} ({state.width}x{state.height}, z {state.z:g}, seed {state.seed}, {what})")
        return 0
    out_dir = Path(args.out_dir)
    for index, image in enumerate(images):
        save_png(image, out_dir / f"frame_{index:04d}.png")
    print(
        f"wrote {count} frames to {out_dir} ({state.width}x{state.height}, "
        f"dt 1/{fps:g} s, speed {state.speed:g} m/s, {what})"
    )
    return 0


def build_parser() -> OneLineParser:
    parser = OneLineParser(prog="bloom-passage", description=__doc__)
    parser.add_argument("--version", action="version", version=f"%(prog)s {version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True

    render = sub.add_parser(
        "render",
        help="render a frame (or a fixed-clock sequence) to PNG",
        description="Render a frame, or a sequence on a fixed clock, to PNG files "
        "(PNG only). Large frames render in tiles: Ctrl-C stops within "
        "about a second, and a terminal shows a progress bar.",
    )
    add_state_arguments(render)
    add_pipeline_arguments(render)
    render.add_argument(
        "--out", type=png_path, help=f"output file, PNG only: the name must end in .png (default {DEFAULT_OUT})"
    )
    render.add_argument("--frames", type=positive_int, help="render N frames on a fixed clock")
    render.add_argument(
        "--fps",
        type=positive_float,
        default=60.0,
        help="sequence clock: time = frame/fps, z advances speed/fps (default 60)",
    )
    render.add_argument("--out-dir", type=output_folder, help="folder for a sequence's frame_NNNN.png files")
    add_film_arguments(render)
    add_cluster_arguments(render, "film or the --frames sequence")
    add_verbose_argument(render)
    render.set_defaults(func=run_render)

    for module in MODULE_COMMANDS:
        module.register(sub)
    return parser


def _restore_ctrl_c() -> None:
    """Ctrl-C raises KeyboardInterrupt even when the parent started us with SIGINT ignored
    (a job started with `&` from a non-interactive shell inherits that), so every command
    can be stopped and cleans up."""
    if threading.current_thread() is not threading.main_thread():
        return
    if signal.getsignal(signal.SIGINT) in (signal.SIG_IGN, signal.SIG_DFL, None):
        signal.signal(signal.SIGINT, signal.default_int_handler)


def main(argv: list[str] | None = None) -> int:
    _restore_ctrl_c()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)  # --define and --factor read shaders/settings.glsl
    except ShaderFolderError as exc:
        sys.stderr.write(f"bloom-passage: error: {exc}\n")
        return 1
    name = f"bloom-passage {args.command}"
    verbose = getattr(args, "verbose", False)
    try:
        with data_on_stdout(getattr(args, STDOUT_OPTION, None) is not None):  # `--json -`: stdout is the JSON's
            return args.func(args)
    except KeyboardInterrupt:
        sys.stderr.write(f"{name}: interrupted\n")
        return 130
    except Exception as exc:  # noqa: BLE001 - every error is one line; --verbose adds the traceback
        if verbose:
            traceback.print_exc()
        if isinstance(exc, FieldError):  # the core names the field; the option takes it here
            sys.stderr.write(f"{name}: error: {option_error(exc)}\n")
            return 2
        if isinstance(exc, ValueError):
            sys.stderr.write(f"{name}: error: {exc}\n")
            return 2
        if isinstance(exc, ShaderCompileError):
            sys.stderr.write(f"{name}: shader error: {exc}\n")
        elif isinstance(exc, (GLUnavailable, ShaderFolderError, parallel.RayMissing, parallel.WorkerError)):
            sys.stderr.write(f"{name}: {exc}\n")
        elif isinstance(exc, OSError):
            sys.stderr.write(
                f"{name}: error: {exc.strerror or exc}" + (f": {exc.filename}" if exc.filename else "") + "\n"
            )
        else:
            sys.stderr.write(
                f"{name}: internal error: {type(exc).__name__}: {exc}"
                + ("" if verbose else " (--verbose prints the traceback)")
                + "\n"
            )
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
