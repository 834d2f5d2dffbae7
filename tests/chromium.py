"""Test support, not part of the package: the browser the page tests and tools/ drive, Debian's
chromium through Playwright, with WebGL2 on ANGLE's SwiftShader (a CPU Vulkan), so it runs on
machines without a GPU (and without its sandbox: --no-sandbox, for containers and root)."""

from __future__ import annotations

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
]


def launch(playwright):
    """A headless chromium (playwright: a sync_playwright() instance)."""
    return playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
