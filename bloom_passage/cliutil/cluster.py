"""The cluster options (--ray, --workers) of the commands whose work parallel.py can spread
over Ray tasks, and the backend they ask for."""

from __future__ import annotations

import argparse
import re

from .option_types import positive_int

_RAY_ADDRESS = re.compile(r"^(?:ray://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]*[A-Za-z0-9])?):(\d{1,5})$")


def ray_address(text: str) -> str:
    """--ray: `auto`, or a Ray cluster's HOST:PORT (ray://HOST:PORT for Ray Client); Ray must
    be installed (the optional extra)."""
    from ..parallel import RAY_EXTRA, ray_installed

    match = _RAY_ADDRESS.fullmatch(text)
    if text != "auto" and not (match and 1 <= int(match.group(1)) <= 65535):
        raise argparse.ArgumentTypeError(
            f"must be auto or a Ray cluster's HOST:PORT (port 1..65535; ray://HOST:PORT for Ray Client), got {text!r}"
        )
    if not ray_installed():
        raise argparse.ArgumentTypeError(f"needs Ray, which is not installed: {RAY_EXTRA}")
    return text


def add_cluster_arguments(parser: argparse.ArgumentParser, work: str = "frames") -> None:
    group = parser.add_argument_group("cluster: the work as Ray tasks (the optional extra, docs/cluster.md)")
    group.add_argument(
        "--ray",
        type=ray_address,
        metavar="auto|ADDRESS",
        help=f"render the {work} on Ray: auto joins the cluster this machine belongs to (or starts "
        "a local one for the run); ADDRESS is a cluster's HOST:PORT",
    )
    group.add_argument(
        "--workers",
        type=positive_int,
        metavar="N",
        help="with --ray: how many workers (Ray actors, one EGL context each; default one per GPU "
        "of the cluster, else one per node)",
    )


def backend_from_args(args):
    """The backend the options ask for (parallel.backend): in-process without --ray; --workers
    without --ray is refused."""
    from ..parallel import backend

    ray, workers = getattr(args, "ray", None), getattr(args, "workers", None)
    if ray is None and workers is not None:
        raise ValueError("--workers needs --ray (auto or a cluster's ADDRESS)")
    return backend(ray, workers)
