"""The diagnostics' subcommands, one module a subcommand (flicker, temporal, steps, budget,
sweep, botany): each declares its options (register), checks them before any work and
prints its summary and tables (run), over the measurements of bloom_passage/diagnostics/,
which import nothing of the CLI. cli.py registers them."""
