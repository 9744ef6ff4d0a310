"""Jobs of the explorer: one child process per channel, a newer job stops the older one.

A :class:`Channel` runs at most one job (a child process of
:mod:`flexdyn.explore.worker`) at a time. Starting a job terminates the running one
(its messages are dropped: a stale result never reaches the page), ``cancel()`` does
the same without starting another. Messages arrive on the event loop through
``loop.add_reader`` on the job's pipe and are handed to ``on_message(channel, msg)``.
"""

from __future__ import annotations

import asyncio
import itertools

__all__ = ["Channel"]

_ids = itertools.count(1)


class _Job:
    def __init__(self, ctx, kind, payload):
        from flexdyn.explore.worker import child_main

        self.id = next(_ids)
        self.conn, child = ctx.Pipe(duplex=False)
        self.proc = ctx.Process(target=child_main, args=(child, kind, payload), daemon=True,
                                name=f"flexdyn-explore-{kind}-{self.id}")
        self.proc.start()
        child.close()
        self.finished = False


class Channel:
    """One kind of job (``update``, ``search``, ``sweep``) with at most one running."""

    def __init__(self, name, *, on_message):
        self.name = name
        self.on_message = on_message
        self.job = None
        self.started = 0.0

    @property
    def running(self) -> bool:
        return self.job is not None and not self.job.finished

    def start(self, kind, payload) -> int:
        """Stop the running job (if any) and start a new one; returns its id."""
        from flexdyn.explore.worker import context

        self.cancel()
        loop = asyncio.get_running_loop()
        job = _Job(context(), kind, payload)
        self.job = job
        self.started = loop.time()
        loop.add_reader(job.conn.fileno(), self._readable, job)
        return job.id

    def _readable(self, job):
        while True:
            try:
                if not job.conn.poll():
                    return
                msg = job.conn.recv()
            except (EOFError, OSError):
                msg = ("done",)
            if job is not self.job or job.finished:
                self._close(job)
                return
            if msg[0] == "done":
                job.finished = True
                self._close(job)
            self.on_message(self, job.id, msg)
            if job.finished:
                return

    def _close(self, job):
        loop = asyncio.get_running_loop()
        try:
            loop.remove_reader(job.conn.fileno())
        except (ValueError, OSError):
            pass
        job.conn.close()
        job.finished = True
        job.proc.join(timeout=0)

    def cancel(self) -> bool:
        """Stop the running job; True if one was running."""
        job, self.job = self.job, None
        if job is None:
            return False
        was_running = not job.finished
        if not job.conn.closed:
            self._close(job)
        if job.proc.is_alive():
            job.proc.terminate()
            job.proc.join(timeout=2.0)
            if job.proc.is_alive():   # pragma: no cover - terminate is enough for numpy code
                job.proc.kill()
                job.proc.join(timeout=2.0)
        return was_running
