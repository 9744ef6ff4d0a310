"""The explorer's web application (Starlette): the page, its websocket, save and load.

Routes
------
``GET /``                 the page (``static/index.html``)
``GET /static/...``       its script and style, and plotly.js from the installed plotly
                          package (nothing is loaded from the network)
``GET /api/model.yaml``   the edited model as YAML, validated (a download)
``POST /api/model``       replace the model by an uploaded model file (YAML text)
``WS  /ws``               edits, view settings, s-plane searches, sweeps, cancels in;
                          the model's fields, results, progress and messages out

Safety: request bodies and websocket messages are size-limited and validated
(:mod:`flexdyn.explore.protocol`, the model schema); YAML is read by the safe loader;
nothing from a request is evaluated; the ``Host`` header must name the bound address
when it is a loopback one (DNS rebinding), and a websocket's ``Origin`` must be the
page's own.
"""

from __future__ import annotations

import asyncio
import json
import re
from contextlib import asynccontextmanager
from pathlib import Path

from flexdyn.errors import InputError

__all__ = ["Explorer", "create_app", "MAX_BODY_BYTES", "MAX_MESSAGE_BYTES"]

STATIC = Path(__file__).parent / "static"
MAX_BODY_BYTES = 512 * 1024        # an uploaded model file
MAX_MESSAGE_BYTES = 16 * 1024      # one websocket message
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1", "[::1]")


def _dumps(obj) -> str:
    return json.dumps(obj, allow_nan=False, separators=(",", ":"))


class Explorer:
    """The state of one explorer: the model, the view, the jobs and the connected pages."""

    def __init__(self, state):
        from flexdyn.explore.compute import default_view
        from flexdyn.explore.jobs import Channel

        self.state = state
        self.view = default_view(state.chain)
        self.region = None                 # last searched s-plane rectangle
        self.clients = set()
        self.last = {}                     # panel -> last message sent
        self.channels = {n: Channel(n, on_message=self._on_message)
                         for n in ("update", "search", "sweep")}
        self.edit_time = None              # loop time the last edit or view change arrived

    # ------------------------------------------------------------------ outgoing
    def model_message(self) -> dict:
        s = self.state
        return {"type": "model", "name": s.chain.name, "source": s.source,
                "damped": bool(s.chain.damped), "state": s.chain.state,
                "version": s.version, "fields": [f.to_dict() for f in s.fields()],
                "elements": s.elements(), "n_stations": s.chain.n_stations,
                "view": self.view, "save_name": self.save_name()}

    def save_name(self) -> str:
        stem = Path(self.state.source).stem or "model"
        return f"{stem}.yaml" if self.state.version == 0 else f"{stem}-explored.yaml"

    async def send(self, ws, msg):
        try:
            await ws.send_text(_dumps(msg))
        except Exception:  # noqa: BLE001 - a closed page: forget it
            self.clients.discard(ws)

    async def broadcast(self, msg):
        for ws in list(self.clients):
            await self.send(ws, msg)

    def _post(self, msg):
        asyncio.ensure_future(self.broadcast(msg))

    def _on_message(self, channel, job_id, msg):
        loop = asyncio.get_running_loop()
        elapsed = loop.time() - channel.started
        if msg[0] == "result":
            _, panel, data = msg
            out = {"type": "result", "panel": panel, "data": data, "job": job_id,
                   "server_seconds": elapsed}
            if channel.name == "update" and self.edit_time is not None:
                # server time from the edit's arrival to this result (bench/bench_explore.py)
                out["server_seconds"] = loop.time() - self.edit_time
            self.last[panel] = out
            self._post(out)
        elif msg[0] == "error":
            _, panel, kind, text = msg
            self._post({"type": "panel-error", "panel": panel, "kind": kind,
                        "message": text, "job": job_id})
        elif msg[0] == "progress":
            _, panel, done, total, data = msg
            self._post({"type": "progress", "panel": panel, "done": done, "total": total,
                        "data": data, "job": job_id})
        elif msg[0] == "done":
            self._post({"type": "done", "channel": channel.name, "job": job_id})

    # ------------------------------------------------------------------ jobs
    def _payload(self):
        return {"data": self.state.data, "source": self.state.source}

    def start_update(self):
        from flexdyn.explore.compute import panels_for

        chain = self.state.chain
        self.channels["update"].start("update", {**self._payload(), "view": self.view,
                                                 "panels": panels_for(chain)})
        self._post({"type": "busy", "channel": "update"})
        if self.region is not None:      # the user's last rectangle, for the new model
            self.start_search(self.region)

    def start_search(self, region):
        from flexdyn.cli.cmd_closedloop import parse_region

        if isinstance(region, str):
            region = parse_region(region, what="region")
        self.region = [float(v) for v in region]
        self.channels["search"].start("search", {**self._payload(), "region": self.region})
        self._post({"type": "busy", "channel": "search", "region": self.region})

    def start_sweep(self, path, values, region):
        known = {f.path for f in self.state.fields() if f.kind == "number"}
        if path not in known:
            raise InputError(f"no numeric field {path!r} to sweep", item="sweep")
        self.channels["sweep"].start("sweep", {**self._payload(), "path": path,
                                               "values": list(values), "region": region})
        self._post({"type": "busy", "channel": "sweep"})

    def cancel(self, name):
        if self.channels[name].cancel():
            self._post({"type": "cancelled", "channel": name})

    def replace(self, state):
        """Explore another model (an uploaded file): stop every job, forget the results."""
        from flexdyn.explore.compute import default_view

        self.shutdown()
        self.state, self.view = state, default_view(state.chain)
        self.region, self.last = None, {}

    def shutdown(self):
        for ch in self.channels.values():
            ch.cancel()

    # ------------------------------------------------------------------ incoming
    async def handle(self, ws, text):
        from flexdyn.explore.protocol import parse_message

        try:
            msg = parse_message(text)
        except InputError as exc:
            await self.send(ws, {"type": "bad-request", "message": str(exc)})
            return
        op = msg.op
        if op in ("edit", "view"):
            self.edit_time = asyncio.get_running_loop().time()
        try:
            if op == "edit":
                self.state.edit(msg.path, msg.value)
                if self.channels["sweep"].cancel():
                    await self.broadcast({"type": "cancelled", "channel": "sweep",
                                          "reason": "the model changed"})
                await self.broadcast(self.model_message())
                await self.broadcast({"type": "accepted", "path": msg.path})
                self.start_update()
            elif op == "view":
                self.view = msg.apply(self.view)
                await self.broadcast(self.model_message())
                self.start_update()
            elif op == "search":
                self.start_search(msg.region)
            elif op == "sweep":
                import numpy as np

                self.start_sweep(msg.path, np.linspace(msg.start, msg.stop, msg.n).tolist(),
                                 msg.region)
            elif op == "cancel":
                self.cancel(msg.job)
        except InputError as exc:
            await self.send(ws, {"type": "input-error", "op": op,
                                 "path": getattr(msg, "path", None), "message": str(exc)})

    async def connected(self, ws):
        self.clients.add(ws)
        await self.send(ws, self.model_message())
        for out in self.last.values():
            await self.send(ws, out)
        if not self.last and not self.channels["update"].running:
            self.start_update()


def _same_origin(ws) -> bool:
    origin = ws.headers.get("origin")
    host = ws.headers.get("host")
    if origin is None:          # not a browser (tests, scripts): no cross-site risk
        return True
    return bool(host) and re.sub(r"^https?://", "", origin) == host


def create_app(explorer: Explorer, *, allowed_hosts=None, on_ready=None):
    """The Starlette application serving ``explorer``.

    ``allowed_hosts``: the ``Host`` names accepted (default: loopback names only);
    ``on_ready()`` is called once the server accepts connections.
    """
    from starlette.applications import Starlette
    from starlette.middleware import Middleware
    from starlette.middleware.trustedhost import TrustedHostMiddleware
    from starlette.responses import FileResponse, JSONResponse, Response
    from starlette.routing import Mount, Route, WebSocketRoute
    from starlette.staticfiles import StaticFiles
    from starlette.websockets import WebSocketDisconnect

    headers = {
        "Content-Security-Policy": ("default-src 'self'; script-src 'self'; "
                                    "style-src 'self' 'unsafe-inline'; img-src 'self' data: "
                                    "blob:; connect-src 'self'; object-src 'none'; "
                                    "frame-ancestors 'none'"),
        "X-Content-Type-Options": "nosniff", "Cache-Control": "no-store",
        "Referrer-Policy": "no-referrer"}

    async def index(request):
        return FileResponse(STATIC / "index.html", headers=headers)

    async def plotly_js(request):
        import plotly

        path = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
        return FileResponse(path, media_type="text/javascript",
                            headers={"Cache-Control": "max-age=3600"})

    async def download(request):
        try:
            text = explorer.state.to_yaml()
        except InputError as exc:
            return JSONResponse({"error": str(exc)}, status_code=400)
        name = explorer.save_name()
        return Response(text, media_type="application/x-yaml", headers={
            **headers, "Content-Disposition": f'attachment; filename="{name}"'})

    async def upload(request):
        from flexdyn.explore.model_state import ModelState

        size = int(request.headers.get("content-length") or 0)
        if size > MAX_BODY_BYTES:
            return JSONResponse({"error": f"a model file has at most {MAX_BODY_BYTES} bytes"},
                                status_code=413)
        body = bytearray()
        async for chunk in request.stream():
            body += chunk
            if len(body) > MAX_BODY_BYTES:
                return JSONResponse(
                    {"error": f"a model file has at most {MAX_BODY_BYTES} bytes"},
                    status_code=413)
        name = re.sub(r"[^A-Za-z0-9._-]", "_", request.query_params.get("name", "upload.yaml"))
        name = name[:100] or "upload.yaml"
        try:
            text = body.decode("utf-8")
        except UnicodeDecodeError:
            return JSONResponse({"error": f"{name}: not UTF-8 text"}, status_code=400)
        try:
            state = ModelState.from_text(text, source=name)
        except InputError as exc:
            return JSONResponse({"error": str(exc)}, status_code=400)
        explorer.replace(state)
        await explorer.broadcast(explorer.model_message())
        explorer.start_update()
        return JSONResponse({"ok": True, "name": state.chain.name})

    async def websocket(ws):
        if not _same_origin(ws):
            await ws.close(code=1008)
            return
        await ws.accept()
        await explorer.connected(ws)
        try:
            while True:
                text = await ws.receive_text()
                if len(text.encode("utf-8")) > MAX_MESSAGE_BYTES:
                    await explorer.send(ws, {"type": "bad-request",
                                             "message": "message too large"})
                    continue
                await explorer.handle(ws, text)
        except WebSocketDisconnect:
            pass
        finally:
            explorer.clients.discard(ws)

    @asynccontextmanager
    async def lifespan(app):
        if on_ready is not None:
            on_ready()
        yield
        explorer.shutdown()

    async def favicon(request):
        return Response(status_code=204)

    routes = [Route("/", index), Route("/favicon.ico", favicon), Route("/static/plotly.min.js", plotly_js),
              Route("/api/model.yaml", download), Route("/api/model", upload, methods=["POST"]),
              WebSocketRoute("/ws", websocket),
              Mount("/static", app=StaticFiles(directory=STATIC), name="static")]
    hosts = list(allowed_hosts) if allowed_hosts else list(LOOPBACK_NAMES)
    return Starlette(routes=routes, lifespan=lifespan,
                     middleware=[Middleware(TrustedHostMiddleware, allowed_hosts=hosts)])
