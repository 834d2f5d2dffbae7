"""Regenerate the golden references: python tools/regen_golden.py

Run it only when a change to the look is intended, look at every PNG it writes, and commit
them with the change that explains why they moved. The states are tests/golden/states.json.
"""

import json
from pathlib import Path

from PIL import Image

from bloom_passage.gl import renderer_string
from bloom_passage.renderer import Renderer
from bloom_passage.state import FrameState

GOLDEN = Path(__file__).resolve().parent.parent / "tests" / "golden"


def main() -> int:
    table = json.loads((GOLDEN / "states.json").read_text())
    renderer = Renderer()
    for name, state in ((n, FrameState.from_mapping(v)) for n, v in table.items() if n != "comment"):
        path = GOLDEN / f"{name}.png"
        Image.fromarray(renderer.render(state)).save(path)
        print(f"wrote {path}")
    print(f"renderer: {renderer_string()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
