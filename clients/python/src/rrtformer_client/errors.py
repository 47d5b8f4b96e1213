"""Errors: the service's problem objects (RFC 9457) raised as exceptions.

Every non-2xx answer becomes a ``RrtformerError`` (a subclass for the
statuses a caller reacts to differently) carrying the problem's ``status``,
``code``, ``title`` and ``detail``, and ``retry_after`` where the service
sent ``Retry-After`` (429 ``RATE_LIMITED``, 503 ``OVERLOADED`` /
``TOO_MANY_SESSIONS``). A batch's per-query problems are the same
exceptions, returned in their query's place instead of raised
(``error_from_problem``). The stream has two errors of its own.
"""

import json
from datetime import datetime, timezone
from email.utils import parsedate_to_datetime
from typing import Any, Dict, Mapping, Optional, Type

from .models import ErrorMessage


class RrtformerError(Exception):
    """A problem object from the service (or a non-problem error answer, then ``code`` is ``None``).

    ``status`` is the HTTP status, ``None`` only for ``StreamUpdateError``
    (a stream ``error`` message has none). ``problem`` is the decoded body.
    """

    def __init__(
        self,
        *,
        status: Optional[int],
        code: Optional[str],
        title: str,
        detail: str,
        type: Optional[str] = None,
        retry_after: Optional[float] = None,
        request_id: Optional[str] = None,
        problem: Optional[Dict[str, Any]] = None,
    ) -> None:
        super().__init__(f"{status or ''} {code or title}: {detail}".strip())
        self.status = status
        self.code = code
        self.title = title
        self.detail = detail
        self.type = type
        self.retry_after = retry_after
        self.request_id = request_id
        self.problem = problem


class BadRequestError(RrtformerError):
    """400: malformed JSON, missing or unknown fields (``INVALID_REQUEST``)."""


class UnauthorizedError(RrtformerError):
    """401: no or a wrong API key (``UNAUTHORIZED``)."""


class NotFoundError(RrtformerError):
    """404: no such route or session (``NOT_FOUND``: unknown, expired, another key's, or the
    replica restarted), or no such stored map (``MAP_NOT_FOUND``: never stored, deleted,
    evicted to make room, or another key's: ``PUT`` it again)."""


class ConflictError(RrtformerError):
    """409 ``MAP_CHANGED``: a ``MapRef``'s ``digest`` is no longer the stored map's (it was replaced)."""


class PreconditionFailedError(RrtformerError):
    """412 ``PRECONDITION_FAILED``: an ``if_match`` / ``if_none_match`` condition on a stored map
    does not hold (``If-None-Match: *`` on a taken id, ``If-Match`` naming another version)."""


class UnprocessableError(RrtformerError):
    """422: a well-formed request the service cannot plan (``START_OCCUPIED``, ``INVALID_MAP``, ...)."""


class RateLimitedError(RrtformerError):
    """429: a session got updates faster than ``max_update_rate``; retry after ``retry_after`` s."""


class ServiceUnavailableError(RrtformerError):
    """503: ``OVERLOADED``, ``TOO_MANY_SESSIONS`` or ``MODEL_UNAVAILABLE``; see ``retry_after``."""


class StreamUpdateError(RrtformerError):
    """An update sent over the stream was rejected (its ``error`` message); the session is unchanged."""

    def __init__(self, message: ErrorMessage) -> None:
        super().__init__(status=None, code=message["code"], title="update rejected", detail=message["detail"])
        self.seq = message["seq"]


class StreamClosedError(ConnectionError):
    """The stream is gone: reconnecting failed every try, the service closed it for good,
    or the connection dropped before an update's answer (which may or may not have been applied)."""


_BY_STATUS: Dict[int, Type[RrtformerError]] = {
    400: BadRequestError,
    401: UnauthorizedError,
    404: NotFoundError,
    409: ConflictError,
    412: PreconditionFailedError,
    422: UnprocessableError,
    429: RateLimitedError,
    503: ServiceUnavailableError,
}


def error_from_answer(status: int, reason: str, headers: Mapping[str, str], body: bytes) -> RrtformerError:
    """The exception for an error answer: its problem object's fields, or, for a body that
    is not one (a proxy's HTML page, say), the reason phrase and the start of the body."""
    problem = _problem(body)
    retry_after = _retry_after(headers.get("retry-after"))
    request_id = headers.get("x-request-id")
    if problem is None:
        text = body.decode("utf-8", "replace").strip()[:500]
        cls = _BY_STATUS.get(status, RrtformerError)
        return cls(status=status, code=None, title=reason, detail=text, retry_after=retry_after, request_id=request_id)
    return error_from_problem(problem, status=status, title=reason, retry_after=retry_after, request_id=request_id)


def error_from_problem(
    problem: Mapping[str, Any],
    *,
    status: Optional[int] = None,
    title: str = "",
    retry_after: Optional[float] = None,
    request_id: Optional[str] = None,
) -> RrtformerError:
    """The exception for a problem object, by its ``status`` (or ``status`` given: the answer's).

    Also a batch item's problem, with the batch's ``request_id``; ``title``
    stands in for a problem without one.
    """
    if status is None:
        status = problem.get("status") if isinstance(problem.get("status"), int) else None
    cls = _BY_STATUS.get(status, RrtformerError) if status is not None else RrtformerError
    return cls(
        status=status,
        code=problem.get("code"),
        title=str(problem.get("title", title)),
        detail=str(problem.get("detail", "")),
        type=problem.get("type"),
        retry_after=retry_after,
        request_id=request_id,
        problem=dict(problem),
    )


def _problem(body: bytes) -> Optional[Dict[str, Any]]:
    try:
        value = json.loads(body)
    except ValueError:
        return None
    return value if isinstance(value, dict) and "code" in value else None


def _retry_after(value: Optional[str]) -> Optional[float]:
    """``Retry-After`` in seconds: delay-seconds as sent, or an HTTP date from now."""
    if value is None:
        return None
    try:
        return float(value)
    except ValueError:
        pass
    try:
        when = parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    if when.tzinfo is None:  # "-0000": UTC without a stated zone
        when = when.replace(tzinfo=timezone.utc)
    return max(0.0, (when - datetime.now(timezone.utc)).total_seconds())
