"""``SessionStream``: a session's WebSocket stream as an async iterator of plans, reconnecting.

The protocol is ``openapi/asyncapi.yaml``: on connect the server sends the
session's current plan, then a ``plan`` message whenever the plan changes;
each client update message gets an ``ack`` or an ``error`` with its
``seq``. One reader task per stream routes plans to the iterator and
answers to ``send()``. When the connection drops the reader reconnects,
waiting by ``Backoff`` between tries, and the first plan after a reconnect
is the session's latest (possibly the one seen last). The stream ends when
the session is deleted or expires (close code 1000) and raises when the
session is gone (``NotFoundError``: the service restarted or another
replica answered) or every reconnect try failed (``StreamClosedError``).
"""

import asyncio
import json
import random
from dataclasses import dataclass
from typing import Dict, Iterator, Mapping, Optional, Sequence, Union, cast

from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import ConnectionClosed, InvalidHandshake, InvalidStatus

from .errors import RrtformerError, StreamClosedError, StreamUpdateError, error_from_answer
from .models import AckMessage, ErrorMessage, PlanMessage, StreamRequest, Update

_NORMAL_CLOSURE = 1000  # the session was deleted or expired: nothing to reconnect to
_MESSAGE_TOO_BIG = 1009  # an update message over the service's max_body_bytes


@dataclass(frozen=True)
class Backoff:
    """Reconnect policy: ``tries`` connection attempts, the first at once, then after
    ``initial`` seconds, growing by ``factor`` up to ``maximum``, each shortened by up
    to ``jitter`` of itself at random (so a fleet does not reconnect in lockstep)."""

    initial: float = 0.2
    maximum: float = 5.0
    factor: float = 2.0
    jitter: float = 0.2
    tries: int = 8

    def delays(self) -> Iterator[float]:
        """The wait before each try."""
        yield 0.0
        delay = self.initial
        for _ in range(self.tries - 1):
            yield delay * (1.0 - self.jitter * random.random())
            delay = min(delay * self.factor, self.maximum)


def stream_url(base_url: str, path: str) -> str:
    """The ``ws://`` / ``wss://`` URL of ``path`` under an ``http(s)://`` base URL."""
    scheme, rest = base_url.split("://", 1)
    ws_scheme = {"http": "ws", "https": "wss"}[scheme.lower()]
    return f"{ws_scheme}://{rest.rstrip('/')}{path}"


class _End:
    """Queued after the last plan: the stream ended, cleanly (``error is None``) or not."""

    def __init__(self, error: Optional[BaseException]) -> None:
        self.error = error


class SessionStream:
    """``async with client.stream(session_id) as stream: async for event in stream: ...``

    Yields every ``plan`` message received (``map_version``, ``reason``,
    ``plan``). ``send()`` sends updates over the same connection.
    ``reconnects`` counts the reconnections made so far.
    """

    def __init__(self, url: str, *, headers: Mapping[str, str], backoff: Backoff) -> None:
        self.url = url
        self.reconnects = 0
        self._headers = dict(headers)
        self._backoff = backoff
        self._ws: Optional[ClientConnection] = None
        self._reader: Optional[asyncio.Task[None]] = None
        self._events: asyncio.Queue[Union[PlanMessage, _End]] = asyncio.Queue()
        self._answers: Dict[int, asyncio.Future[AckMessage]] = {}
        self._next_seq = 1
        self._finished = False

    async def __aenter__(self) -> "SessionStream":
        await self.open()
        return self

    async def __aexit__(self, *exc_info: object) -> None:
        await self.close()

    async def open(self) -> None:
        """Connect (with the reconnect policy's tries) and start reading."""
        self._ws = await self._connect()
        self._reader = asyncio.create_task(self._read())

    async def close(self) -> None:
        """Close the connection; the iterator ends after the plans already received."""
        if self._reader is not None:
            self._reader.cancel()
            await asyncio.gather(self._reader, return_exceptions=True)
        if self._ws is not None:
            await self._ws.close()
        self._finish(None)

    def __aiter__(self) -> "SessionStream":
        return self

    async def __anext__(self) -> PlanMessage:
        item = await self._events.get()
        if isinstance(item, _End):
            self._events.put_nowait(item)  # every later call ends the same way
            if item.error is not None:
                raise item.error
            raise StopAsyncIteration
        return item

    async def send(self, updates: Union[Update, Sequence[Update]]) -> AckMessage:
        """Send one update or a batch (applied atomically) and wait for its ``ack``.

        Raises ``StreamUpdateError`` when the service rejects it (the session is
        unchanged) and ``StreamClosedError`` when the connection is down or
        drops before the answer (reconnecting goes on; the update may or may
        not have been applied: look at the next plan's ``map_version``).
        When the ack says ``replanned``, a ``plan`` message follows.
        """
        seq = self._next_seq
        self._next_seq += 1
        message: StreamRequest = {"seq": seq}
        if isinstance(updates, dict):
            message["update"] = updates
        else:
            message["updates"] = list(updates)
        answer: asyncio.Future[AckMessage] = asyncio.get_running_loop().create_future()
        self._answers[seq] = answer
        try:
            if self._ws is None:
                raise StreamClosedError("the stream is not open")
            try:
                await self._ws.send(json.dumps(message))
            except ConnectionClosed as closed:
                raise StreamClosedError("the stream is reconnecting; the update was not sent") from closed
            return await answer
        finally:
            del self._answers[seq]

    async def _read(self) -> None:
        try:
            while True:
                ws = self._ws
                assert ws is not None
                try:
                    while True:
                        self._dispatch(json.loads(await ws.recv()))
                except ConnectionClosed as closed:
                    code = None if closed.rcvd is None else closed.rcvd.code  # None: dropped without a close frame
                self._fail_answers(StreamClosedError("the connection closed before the update's answer came"))
                if code == _NORMAL_CLOSURE:
                    self._finish(None)
                    return
                if code == _MESSAGE_TOO_BIG:
                    self._finish(StreamClosedError("the service closed the stream: a message over its max_body_bytes"))
                    return
                self._ws = await self._connect()
                self.reconnects += 1
        except Exception as error:  # handed to the iterator, never lost
            self._fail_answers(StreamClosedError(f"the stream failed: {error}"))
            self._finish(error)

    def _dispatch(self, message: Dict[str, object]) -> None:
        kind = message.get("type")
        if kind == "plan":
            self._events.put_nowait(cast(PlanMessage, message))
        elif kind in ("ack", "error"):
            answer = self._answers.get(cast(int, message.get("seq")))
            if answer is None or answer.done():
                return  # an answer to a message this client did not send with a seq
            if kind == "ack":
                answer.set_result(cast(AckMessage, message))
            else:
                answer.set_exception(StreamUpdateError(cast(ErrorMessage, message)))

    def _fail_answers(self, error: StreamClosedError) -> None:
        for answer in self._answers.values():
            if not answer.done():
                answer.set_exception(error)

    def _finish(self, error: Optional[BaseException]) -> None:
        if not self._finished:
            self._finished = True
            self._events.put_nowait(_End(error))

    async def _connect(self) -> ClientConnection:
        last: Optional[BaseException] = None
        for delay in self._backoff.delays():
            await asyncio.sleep(delay)
            try:
                # Plans are not bounded by the service's max_body_bytes: no size limit.
                return await connect(self.url, additional_headers=self._headers, max_size=None)
            except InvalidStatus as refused:
                answer = refused.response
                body = bytes(answer.body or b"")
                problem = error_from_answer(answer.status_code, answer.reason_phrase, answer.headers, body)
                if not _worth_retrying(problem):
                    raise problem from None
                last = problem
            except (OSError, EOFError, asyncio.TimeoutError, InvalidHandshake) as error:
                last = error
        raise StreamClosedError(f"could not connect to {self.url} in {self._backoff.tries} tries: {last}") from last


def _worth_retrying(problem: RrtformerError) -> bool:
    """Overload and server errors pass; a missing session or a refused key does not."""
    return problem.status is not None and (problem.status == 429 or problem.status >= 500)
