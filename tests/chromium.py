"""Test support, not part of the package: the browser the page tests and tools/ drive, Debian's
chromium through Playwright, with WebGL2 on ANGLE's SwiftShader (a CPU Vulkan), so it runs on
machines without a GPU (and without its sandbox: --no-sandbox, for containers and root); the
page's server in a thread (serve, close_server); and PageUnderTest, a page with what it said
on the console. The fixtures built on them (server, browser, open_page) are conftest.py's."""

from __future__ import annotations

import io
import threading
from pathlib import Path

import numpy as np
from PIL import Image

CHROMIUM = "/usr/bin/chromium"
VIEW = {"width": 160, "height": 90}
SMALL = "w=64&h=36"  # fixed framebuffer for the interaction tests
FRAME_TIMEOUT_MS = 90_000  # first frame measured at 2-5 s; a loaded CI box is slower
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


def serve(shaders: Path | None = None, live_reload: bool = False, web: Path | None = None):
    """The page's server in this process, on a free loopback port, in a thread."""
    from bloom_passage.resources import shader_dir, web_dir
    from bloom_passage.server import make_server

    server = make_server(
        "127.0.0.1", 0, web_root=web or web_dir(), shader_root=shaders or shader_dir(), live_reload=live_reload
    )
    threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()
    return server


def close_server(server):
    server.shutdown()
    server.server_close()


class PageUnderTest:
    """A page plus everything it said on the console."""

    def __init__(
        self, browser, url: str, viewport=VIEW, init_script: str | None = None, touch=False, device_scale_factor=1
    ):
        self.context = browser.new_context(viewport=viewport, device_scale_factor=device_scale_factor, has_touch=touch)
        if init_script:
            self.context.add_init_script(init_script)
        self.page = self.context.new_page()
        self.errors: list[str] = []
        self.page.on(
            "console", lambda m: self.errors.append(f"console.{m.type}: {m.text}") if m.type == "error" else None
        )
        self.page.on("pageerror", lambda e: self.errors.append(f"pageerror: {e}"))
        self.page.goto(url)

    def state(self) -> dict:
        return self.page.evaluate("bloomPassage.state()")

    def info(self) -> dict:
        return self.page.evaluate(
            "({status: bloomPassage.status, frames: bloomPassage.frames,"
            " compiles: bloomPassage.compiles, error: bloomPassage.shaderError,"
            " framebuffer: bloomPassage.framebuffer, renderer: bloomPassage.renderer})"
        )

    def wait_frames(self, count: int, timeout=FRAME_TIMEOUT_MS) -> None:
        """Wait until `count` frames were drawn; fail at once if the page cannot draw."""
        self.page.wait_for_function(
            f"() => window.bloomPassage && (bloomPassage.frames >= {count}"
            " || ['failed', 'no-webgl2'].includes(bloomPassage.status))",
            timeout=timeout,
        )
        info = self.info()
        assert info["frames"] >= count, (
            f"the page stopped with status {info['status']!r} after {info['frames']} frames:\n{info['error']}"
        )

    def wait(self, expression: str, timeout=FRAME_TIMEOUT_MS) -> None:
        self.page.wait_for_function(f"() => {expression}", timeout=timeout)

    def screenshot(self, hide_stats: bool = True) -> np.ndarray:
        if hide_stats:
            self.page.evaluate("document.getElementById('stats').style.visibility = 'hidden'")
        png = self.page.screenshot(timeout=FRAME_TIMEOUT_MS)  # it waits for a frame: as slow as one
        if hide_stats:
            self.page.evaluate("document.getElementById('stats').style.visibility = ''")
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))

    def close(self) -> None:
        self.context.close()
