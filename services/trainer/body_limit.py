"""A request body limit checked while the body is read, answered as a JSON 413.

Starlette's own limit answers in plain text; the trainer's clients get one JSON shape
for every refusal. A declared Content-Length over the limit is refused before reading;
a body that grows past it (chunked) is cut off at the first chunk too many.
"""

from __future__ import annotations

from starlette.datastructures import Headers
from starlette.exceptions import HTTPException
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send


class BodyTooLargeError(HTTPException):
    def __init__(self) -> None:
        super().__init__(status_code=413, detail="body too large")


class BodySizeLimit:
    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    def _refusal(self) -> JSONResponse:
        detail = f"body: larger than {self.max_bytes} bytes (--max-upload-mb)"
        return JSONResponse({"detail": detail, "errors": []}, status_code=413)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = Headers(scope=scope).get("content-length", "")
        if declared.isdigit() and int(declared) > self.max_bytes:
            await self._refusal()(scope, receive, send)
            return
        total = 0
        exceeded = False
        refused = False

        async def limited_receive() -> Message:
            nonlocal total, exceeded
            message = await receive()
            if message["type"] == "http.request":
                total += len(message.get("body", b""))
                if total > self.max_bytes:
                    exceeded = True
                    raise BodyTooLargeError
            return message

        async def guarded_send(message: Message) -> None:
            nonlocal refused
            if not exceeded:
                await send(message)
            elif message["type"] == "http.response.start" and not refused:
                # Whatever the app made of the cut-off body, the answer is the 413.
                refused = True
                await self._refusal()(scope, receive, send)

        try:
            await self.app(scope, limited_receive, guarded_send)
        except BodyTooLargeError:
            if not refused:
                await self._refusal()(scope, receive, send)
