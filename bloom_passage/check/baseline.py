"""The accepted baseline: a small file in the repository (check-baseline.json, beside
check.toml) that names the commit whose shaders were last accepted, their digest, the reason
given, and that tree's figures on the suite's views for each GL renderer they were measured
on (as Skia Gold keeps a baseline per driver). `bloom-passage check` without --baseline
compares the candidate with these figures; where this renderer has none, or the suite's run
settings changed since (suite.Suite.digest), it measures the accepted commit instead.
`bloom-passage check --accept REASON` writes it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from ..images import writing

BASELINE_FILE = "check-baseline.json"
FORMAT = 1
HISTORY = 20  # accepts remembered (commit, digest, reason, date), newest first


def view_key(key: dict) -> str:
    return json.dumps(key, sort_keys=True)


@dataclass
class Accepted:
    commit: str
    shader_digest: str
    reason: str
    date: str
    suite_digest: str
    figures: dict[str, dict[str, dict]] = field(default_factory=dict)  # renderer -> view key -> ViewFigures json
    history: list[dict] = field(default_factory=list)

    def figures_for(self, renderer: str, suite_digest: str) -> dict[str, dict] | None:
        """This renderer's figures by view key, if they were measured with these run settings."""
        if suite_digest != self.suite_digest:
            return None
        return self.figures.get(renderer)


def load_accepted(path: Path) -> Accepted | None:
    """The accepted baseline in `path`, None when there is no such file; ValueError when it
    is not one (one line naming the file)."""
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("format") != FORMAT:
            raise ValueError(f"format {data.get('format')!r}, this version reads {FORMAT}")
        accepted = data["accepted"]
        return Accepted(
            str(accepted["commit"]),
            str(accepted["shader_digest"]),
            str(accepted["reason"]),
            str(accepted["date"]),
            str(data["suite_digest"]),
            dict(data.get("figures", {})),
            list(data.get("history", [])),
        )
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError, AttributeError) as exc:
        raise ValueError(f"{path}: not an accepted baseline ({exc})") from None


def write_accepted(path: Path, accepted: Accepted) -> Path:
    entry = {
        "commit": accepted.commit,
        "shader_digest": accepted.shader_digest,
        "reason": accepted.reason,
        "date": accepted.date,
    }
    history = [entry, *[h for h in accepted.history if h != entry]][:HISTORY]
    payload = {
        "format": FORMAT,
        "accepted": entry,
        "suite_digest": accepted.suite_digest,
        "figures": accepted.figures,
        "history": history,
    }
    text = json.dumps(payload, indent=1, sort_keys=False) + "\n"
    with writing(Path(path), text=True) as handle:
        handle.write(text)
    return Path(path)
