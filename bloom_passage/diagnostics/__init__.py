"""SPEC §10 diagnostics: flicker, step violations, march budget, and the speed/accuracy sweep."""
