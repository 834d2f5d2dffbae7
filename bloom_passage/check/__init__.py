"""`bloom-passage check`, a gate for shader edits (docs/check.md), one job a module: the
declared suite and its measures (suite), one view measured in a tree's own process (views,
worker) and the process seen from the check (session), the accepted baseline file
(baseline), the run from trees to verdicts (run), the decision on figures alone (decide),
and the reports (report). It imports the core and the diagnostics, nothing of the CLI
(commands/check.py holds the options)."""
