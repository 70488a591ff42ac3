"""Caps that keep one client (or fifty) from exhausting the server: body size, concurrency.

- ``BodySizeLimit``: a request body larger than ``MAX_BODY_BYTES`` is refused with 413 before
  it is parsed (by ``Content-Length``, and by counting when the body comes chunked).
- ``ConcurrencyLimit``: at most ``n`` requests are inside the app at once; the others wait in
  the event loop (costing no thread and no database connection). Without it, fifty clients
  take every worker thread, the database pool (``POOL_SIZE + POOL_OVERFLOW``) runs dry and
  SQLite's single writer lock times out: 500s instead of a short queue. SQLite takes one
  writer at a time (``BEGIN IMMEDIATE``), so there the limit is small.
"""

from __future__ import annotations

import asyncio
import json
from typing import Any

MAX_BODY_BYTES = 1024 * 1024  # a study body with 63 factors x 64 levels is ~100 kB
SQLITE_CONCURRENCY = 4
SERVER_DB_CONCURRENCY = 24
POOL_SIZE = 10
POOL_OVERFLOW = 30  # POOL_SIZE + POOL_OVERFLOW > every concurrency limit above
POOL_TIMEOUT_S = 60
# liveness is answered even when every slot is taken (a monitor must not see a full queue)
UNQUEUED_PATHS = frozenset({"/health", "/api/v1/health"})


def concurrency_for(database_url: str) -> int:
    return SQLITE_CONCURRENCY if database_url.startswith("sqlite") else SERVER_DB_CONCURRENCY


async def _send_json(send: Any, status: int, detail: str) -> None:
    body = json.dumps({"detail": detail}).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
                (b"connection", b"close"),
            ],
        }
    )
    await send({"type": "http.response.body", "body": body})


class BodySizeLimit:
    def __init__(self, app: Any, max_bytes: int = MAX_BODY_BYTES) -> None:
        self.app, self.max_bytes = app, max_bytes

    async def __call__(self, scope: dict, receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        too_large = f"body: larger than the limit of {self.max_bytes} bytes"
        for name, value in scope.get("headers", []):
            if name == b"content-length":
                try:
                    length = int(value)
                except ValueError:
                    await _send_json(send, 400, "Content-Length: not a number")
                    return
                if length > self.max_bytes:
                    await _send_json(send, 413, too_large)
                    return
        if any(name == b"content-length" for name, _ in scope.get("headers", [])):
            await self.app(scope, receive, send)  # the server stops at Content-Length
            return
        # chunked (no Content-Length): read it here, up to the limit, then hand it on
        chunks: list[bytes] = []
        seen = 0
        while True:
            message = await receive()
            if message["type"] != "http.request":
                await self.app(scope, _replay([message], receive), send)
                return
            chunk = message.get("body", b"")
            seen += len(chunk)
            if seen > self.max_bytes:
                await _send_json(send, 413, too_large)
                return
            chunks.append(chunk)
            if not message.get("more_body", False):
                break
        body = {"type": "http.request", "body": b"".join(chunks), "more_body": False}
        await self.app(scope, _replay([body], receive), send)


def _replay(messages: list[dict], receive: Any) -> Any:
    async def replayed() -> dict:
        if messages:
            return messages.pop(0)
        return await receive()

    return replayed


class ConcurrencyLimit:
    def __init__(self, app: Any, limit: int) -> None:
        self.app = app
        self.limit = limit
        self._semaphore: asyncio.Semaphore | None = None

    async def __call__(self, scope: dict, receive: Any, send: Any) -> None:
        if scope["type"] != "http" or scope.get("path") in UNQUEUED_PATHS:
            await self.app(scope, receive, send)
            return
        if self._semaphore is None:  # created in the server's event loop
            self._semaphore = asyncio.Semaphore(self.limit)
        async with self._semaphore:
            await self.app(scope, receive, send)
