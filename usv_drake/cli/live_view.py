"""The page ``run --meshcat`` prints: the live Meshcat view with its legend and clock.

Meshcat's own live page cannot be added to, so a small server on another local port serves
a page that frames it and draws the legend and the simulated time over it
(:func:`usv_drake.systems.view_guides.live_page_html`). The clock reads the time of the
last frame the visualiser drew, from this server's ``/time``.
"""

import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from usv_drake.systems.view_guides import live_page_html
from usv_drake.systems.visualizer import FleetVisualizer


class LiveView:
    """Serves the live page on ``localhost`` (a free port) until :meth:`close`.

    Args:
        meshcat_url: The live Meshcat view's address.
        visualizer: The fleet's visualiser (its legend, grid and latest time).
    """

    def __init__(self, meshcat_url: str, visualizer: FleetVisualizer):
        page = live_page_html(meshcat_url, visualizer.legend(), visualizer.grid).encode()

        class Handler(BaseHTTPRequestHandler):
            def do_GET(self) -> None:  # noqa: N802 (the http.server name)
                if self.path.split("?")[0] == "/time":
                    body = json.dumps({"t": visualizer.latest_time}).encode()
                    kind = "application/json"
                elif self.path.split("?")[0] in ("/", "/index.html"):
                    body, kind = page, "text/html; charset=utf-8"
                else:
                    self.send_error(404)
                    return
                self.send_response(200)
                self.send_header("Content-Type", kind)
                self.send_header("Cache-Control", "no-store")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, *args) -> None:  # quiet: the run prints its own lines
                pass

        self._server = ThreadingHTTPServer(("localhost", 0), Handler)
        self._server.daemon_threads = True
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        """The page's address."""
        return f"http://localhost:{self._server.server_address[1]}"

    def close(self) -> None:
        """Stops serving (the thread this object started)."""
        self._server.shutdown()
        self._server.server_close()
