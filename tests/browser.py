"""Screenshots of a local HTML page in headless Chromium, over the DevTools pipe.

Chromium's ``--remote-debugging-pipe`` reads DevTools commands (JSON, each ended by a NUL
byte) on file descriptor 3 and answers on descriptor 4, so no network port and no
third-party client are needed.
"""

import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
    "--remote-debugging-pipe",
]


def chromium_path() -> str | None:
    """The Chromium executable, when installed."""
    for candidate in ("/usr/bin/chromium", "chromium", "chromium-browser"):
        found = shutil.which(candidate)
        if found:
            return found
    return None


class Browser:
    """One headless Chromium, driven through the DevTools protocol on a pipe."""

    def __init__(self, width: int = 800, height: int = 800, timeout: float = 60.0):
        executable = chromium_path()
        if executable is None:
            raise RuntimeError("chromium is not installed")
        self._profile = tempfile.TemporaryDirectory(prefix="usv-chromium-")
        to_browser_read, self._to_browser = os.pipe()
        self._from_browser, from_browser_write = os.pipe()

        def map_descriptors():  # runs in the child: its fd 3 reads, its fd 4 writes
            # Move both out of the way first, in case either already is 3 or 4.
            read_end = fcntl.fcntl(to_browser_read, fcntl.F_DUPFD, 10)
            write_end = fcntl.fcntl(from_browser_write, fcntl.F_DUPFD, 10)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        self._process = subprocess.Popen(
            [
                executable,
                *CHROMIUM_FLAGS,
                f"--user-data-dir={self._profile.name}",
                f"--window-size={width},{height}",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            pass_fds=(3, 4),  # the child's, made by map_descriptors before the close
            preexec_fn=map_descriptors,
        )
        os.close(to_browser_read)
        os.close(from_browser_write)
        self._timeout = timeout
        self._next_id = 0
        self._buffer = b""
        self._session: str | None = None
        self._width, self._height = width, height

    def call(self, method: str, params: dict | None = None, session: bool = True) -> dict:
        """Sends one DevTools command and returns its result."""
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session and self._session is not None:
            message["sessionId"] = self._session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + self._timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def _read_message(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("chromium did not answer in time")
            ready, _, _ = select.select([self._from_browser], [], [], left)
            if ready:
                chunk = os.read(self._from_browser, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the DevTools pipe")
                self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def open(self, path: Path) -> None:
        """Opens a local file in a new page and waits for it to load."""
        target = self.call("Target.createTarget", {"url": "about:blank"}, session=False)
        attached = self.call(
            "Target.attachToTarget", {"targetId": target["targetId"], "flatten": True}, False
        )
        self._session = attached["sessionId"]
        self.call(
            "Emulation.setDeviceMetricsOverride",
            {"width": self._width, "height": self._height, "deviceScaleFactor": 1, "mobile": False},
        )
        self.call("Page.enable")
        self.call("Page.navigate", {"url": Path(path).resolve().as_uri()})
        deadline = time.monotonic() + self._timeout
        while time.monotonic() < deadline:
            state = self.call(
                "Runtime.evaluate", {"expression": "document.readyState", "returnByValue": True}
            )
            if state.get("result", {}).get("value") == "complete":
                return
            time.sleep(0.1)
        raise TimeoutError(f"{path} did not load")

    def open_page(self, url: str) -> None:
        """Opens a URL in a new page and returns at once (the page may still be loading)."""
        target = self.call("Target.createTarget", {"url": "about:blank"}, session=False)
        attached = self.call(
            "Target.attachToTarget", {"targetId": target["targetId"], "flatten": True}, False
        )
        self._session = attached["sessionId"]
        self.call(
            "Emulation.setDeviceMetricsOverride",
            {"width": self._width, "height": self._height, "deviceScaleFactor": 1, "mobile": False},
        )
        self.call("Page.navigate", {"url": url})

    def screenshot(self) -> bytes:
        """The page as PNG bytes."""
        return base64.b64decode(self.call("Page.captureScreenshot", {"format": "png"})["data"])

    def close(self) -> None:
        """Ends Chromium (the one this object started) and removes its profile."""
        try:
            self.call("Browser.close", session=False)
            self._process.wait(timeout=10)
        except Exception:  # noqa: BLE001 (a stuck browser is killed below)
            pass
        if self._process.poll() is None:
            self._process.kill()
            self._process.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)
        self._profile.cleanup()

    def __enter__(self) -> "Browser":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
