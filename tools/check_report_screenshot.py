"""docs/check-report.png: the HTML report of a check that fails, as Chromium shows it.

    python tools/check_report_screenshot.py [--out docs/check-report.png]

Copies the shaders, raises the TAA's new-frame weight where pixels stand (BP_TAA_ALPHA_SLOW
0.15 -> 0.5, a temporal weight edit), runs `bloom-passage check --quick` on that copy
against the shipped shaders with --report into a temporary folder, opens the report's
index.html from the file system in Debian's chromium (SwiftShader) and saves the top of the
page, the verdict, the regressions, the table and the chart.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from bloom_passage.cliutil import OneLineParser, png_path
from bloom_passage.resources import shipped_shader_dir

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the browser the page tests drive
from chromium import launch

EDIT = ("#define BP_TAA_ALPHA_SLOW 0.15 ", "#define BP_TAA_ALPHA_SLOW 0.50 ")
VIEWPORT = {"width": 1280, "height": 1400}


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=png_path, default="docs/check-report.png")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    scratch = Path(tempfile.mkdtemp(prefix="bloom-check-report-"))
    try:
        copy = scratch / "shaders"
        shutil.copytree(shipped_shader_dir(), copy)
        settings = copy / "settings.glsl"
        settings.write_text(settings.read_text().replace(*EDIT, 1))
        env = {**os.environ, "BLOOM_PASSAGE_SHADER_DIR": str(copy)}
        command = [
            sys.executable,
            "-m",
            "bloom_passage",
            "check",
            "--quick",
            "--baseline",
            str(shipped_shader_dir()),
            "--report",
            str(scratch / "report"),
        ]
        done = subprocess.run(command, env=env)
        if done.returncode not in (0, 3):
            return done.returncode
        with sync_playwright() as playwright:
            browser = launch(playwright)
            page = browser.new_page(viewport=VIEWPORT)
            page.goto((scratch / "report" / "index.html").as_uri())
            page.wait_for_load_state("load")
            page.screenshot(path=args.out)
            browser.close()
        print(f"wrote {args.out}")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
