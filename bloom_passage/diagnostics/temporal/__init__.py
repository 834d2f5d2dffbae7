"""What `bloom-passage temporal` measures: each pipeline against a film of the same flight
(bloom_passage/commands/temporal.py, the command, has the full story). One job a module: the
methods and their stacks (methods), the still camera (still), the chart and strip
(pictures); their public names are importable from here."""

from .methods import (
    ARTICLE_POP_PCT,
    ARTICLE_STILL_POP_PCT,
    DEFAULT_METHOD,
    DEFAULT_WARMUP,
    METHODS,
    SLOW_SPEED,
    FilmConvergence,
    Method,
    MethodRow,
    TemporalResult,
    evaluations_per_pixel,
    film_convergence,
    film_stack,
    luminance_stack,
    march_defines,
    method_stack,
    run_methods,
)
from .pictures import chart, strip
from .still import StillResult, converged_reference, jitter_mean, run_still

__all__ = [
    "ARTICLE_POP_PCT",
    "ARTICLE_STILL_POP_PCT",
    "DEFAULT_METHOD",
    "DEFAULT_WARMUP",
    "METHODS",
    "SLOW_SPEED",
    "FilmConvergence",
    "Method",
    "MethodRow",
    "StillResult",
    "TemporalResult",
    "chart",
    "converged_reference",
    "evaluations_per_pixel",
    "film_convergence",
    "film_stack",
    "jitter_mean",
    "luminance_stack",
    "march_defines",
    "method_stack",
    "run_methods",
    "run_still",
    "strip",
]
