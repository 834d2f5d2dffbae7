"""Regenerate docs/page-screenshot.png from the real page in Debian chromium (Playwright).

    python tools/page_screenshot.py [--out docs/page-screenshot.png] [--state "seed=1&z=23"]

The page is served by `bloom_passage.server` on a free loopback port, rendered once at a
fixed framebuffer the size of the window (SwiftShader takes about half a minute for
640x360), with the control panel open (`H`).
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path

from bloom_passage.server import make_server

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))  # the browser the page tests drive (tests/chromium.py)
from chromium import launch  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "page-screenshot.png")
    parser.add_argument("--state", default="seed=1&z=23&t=2", help="URL state of the view")
    parser.add_argument("--size", type=int, nargs=2, default=(640, 360), metavar=("W", "H"))
    args = parser.parse_args()

    from playwright.sync_api import sync_playwright

    width, height = args.size
    server = make_server("127.0.0.1", 0, live_reload=False)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        with sync_playwright() as playwright:
            browser = launch(playwright)
            page = browser.new_page(viewport={"width": width, "height": height}, device_scale_factor=1)
            errors = []
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            started = time.monotonic()
            page.goto(f"{server.url}?{args.state}&w={width}&h={height}&paused=1")
            page.wait_for_function(
                "() => bloomPassage.frames >= 1 || bloomPassage.status === 'failed'", timeout=600_000
            )
            if page.evaluate("bloomPassage.frames") < 1:
                print(f"the page did not draw: {page.evaluate('bloomPassage.shaderError')}", file=sys.stderr)
                return 1
            page.keyboard.press("h")
            time.sleep(0.5)
            args.out.parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(args.out), timeout=600_000)  # waits for the GPU to finish
            browser.close()
            if errors:
                print("console errors:\n" + "\n".join(errors), file=sys.stderr)
                return 1
            print(f"wrote {args.out} ({width}x{height}, {time.monotonic() - started:.0f} s)")
    finally:
        server.shutdown()
        server.server_close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
