"""What every subcommand shares, one job a module: the one-line parser and --verbose
(parser), the argument types (option_types), the output-path checks made before any work
(outputs), the frame state's options and --state (state_options), and the pipeline, stage,
film and --define options (pipeline_options), and --ray/--workers (cluster). Each group is declared once; its public names
are importable from here."""

from .option_types import (clock_fps, define_pair, finite_float, gaze_offset, host_name, int_in, nonnegative_float,
                           nonnegative_int, port_number, positive_float, positive_int, seed_int, setting_value,
                           shutter_angle, travel_coordinate, unit_interval, url_flag, wind_clock)
from .cluster import add_cluster_arguments, backend_from_args, ray_address
from .outputs import json_path, output_file, output_folder, png_path
from .parser import OneLineParser, add_verbose_argument
from .pipeline_options import (FILM_OPTIONS, PIPELINE_OPTIONS, STAGE_DEFINES, PipelineChoice, add_define_argument,
                               add_film_arguments, add_pipeline_arguments, defines_from_args, film_from_args,
                               pipeline_from_args, refuse_with_film, warmup_from_args)
from .state_options import PAGE_ONLY_KEYS, PIPELINE_KEYS, STATE_KEYS, add_state_arguments, state_from_args

__all__ = ["FILM_OPTIONS", "PAGE_ONLY_KEYS", "PIPELINE_KEYS", "PIPELINE_OPTIONS", "STAGE_DEFINES", "STATE_KEYS",
           "OneLineParser", "PipelineChoice", "add_cluster_arguments", "add_define_argument", "add_film_arguments", "add_pipeline_arguments",
           "add_state_arguments", "add_verbose_argument", "clock_fps", "define_pair", "defines_from_args",
           "film_from_args", "finite_float", "gaze_offset", "host_name", "int_in", "json_path", "nonnegative_float",
           "nonnegative_int", "output_file", "output_folder", "pipeline_from_args", "png_path", "port_number",
           "positive_float", "positive_int", "refuse_with_film", "seed_int", "setting_value", "shutter_angle",
           "backend_from_args", "ray_address", "state_from_args", "travel_coordinate", "unit_interval", "url_flag", "warmup_from_args", "wind_clock"]
