"""Regenerate the golden references: python tools/regen_golden.py

Run it only when a change to the look is intended, look at every PNG it writes, and commit
them with the change that explains why they moved.
"""

import sys
from pathlib import Path

from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parent))
from golden_states import GOLDEN_STATES  # noqa: E402

from bloom_passage.gl import renderer_string  # noqa: E402
from bloom_passage.renderer import Renderer  # noqa: E402

OUT = Path(__file__).resolve().parent.parent / "tests" / "golden"


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    renderer = Renderer()
    for name, state in GOLDEN_STATES.items():
        path = OUT / f"{name}.png"
        Image.fromarray(renderer.render(state)).save(path)
        print(f"wrote {path}")
    print(f"renderer: {renderer_string()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
