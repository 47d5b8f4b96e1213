"""Error answers that the running service does not give on demand: non-problem bodies, dates, batch items."""

import json
from datetime import datetime, timedelta, timezone
from email.utils import format_datetime
from typing import Dict

import httpx
import pytest

from rrtformer_client import ConflictError, RrtformerError, ServiceUnavailableError, UnprocessableError, routes


def _answer(status: int, body: bytes, headers: Dict[str, str]) -> httpx.Response:
    return httpx.Response(status, content=body, headers=headers, request=httpx.Request("POST", "http://x/v1/plan"))


def _problem(code: str, status: int) -> Dict[str, object]:
    kind = f"urn:rrtformer:problem:{code}"
    return {"type": kind, "title": code.title(), "status": status, "detail": "-", "code": code}


def test_a_problem_with_retry_after_seconds() -> None:
    problem = {"type": "urn:rrtformer:problem:OVERLOADED", "title": "Overloaded", "status": 503}
    body = json.dumps({**problem, "detail": "queue full", "code": "OVERLOADED"}).encode()
    response = _answer(503, body, {"content-type": "application/problem+json", "retry-after": "2"})
    with pytest.raises(ServiceUnavailableError) as raised:
        routes.answer(routes.PLAN, response)
    assert (raised.value.code, raised.value.detail, raised.value.retry_after) == ("OVERLOADED", "queue full", 2.0)


def test_retry_after_as_an_http_date() -> None:
    when = format_datetime(datetime.now(timezone.utc) + timedelta(seconds=30), usegmt=True)
    response = _answer(503, b"{}", {"retry-after": when})
    with pytest.raises(ServiceUnavailableError) as raised:
        routes.answer(routes.PLAN, response)
    assert raised.value.retry_after is not None and 25 < raised.value.retry_after <= 30


def test_an_answer_that_is_no_problem_object() -> None:
    response = _answer(502, b"<html>Bad Gateway</html>", {"content-type": "text/html"})
    with pytest.raises(RrtformerError) as raised:
        routes.answer(routes.PLAN, response)
    error = raised.value
    assert type(error) is RrtformerError
    assert (error.status, error.code, error.title) == (502, None, "Bad Gateway")
    assert error.detail == "<html>Bad Gateway</html>"


def test_batch_items_take_their_class_from_their_own_status() -> None:
    plan = {"status": "timeout", "nav2_error_code": 5, "path": [], "cost": None}
    results = [_problem("MODEL_UNAVAILABLE", 503), plan, _problem("START_OCCUPIED", 422), _problem("FUTURE_CODE", 418)]
    body = json.dumps({"results": results}).encode()
    response = _answer(200, body, {"content-type": "application/json", "x-request-id": "req-1"})
    unavailable, planned, occupied, unknown = routes.batch_results(response)
    assert planned == plan  # an unsolved plan is an answer, not a problem
    assert isinstance(unavailable, ServiceUnavailableError) and unavailable.code == "MODEL_UNAVAILABLE"
    assert isinstance(occupied, UnprocessableError) and (occupied.status, occupied.detail) == (422, "-")
    assert type(unknown) is RrtformerError and (unknown.status, unknown.code) == (418, "FUTURE_CODE")
    assert {unavailable.request_id, occupied.request_id, unknown.request_id} == {"req-1"}
    assert unavailable.retry_after is None


def test_a_refused_batch_raises() -> None:
    response = _answer(409, json.dumps(_problem("MAP_CHANGED", 409)).encode(), {"x-request-id": "req-2"})
    with pytest.raises(ConflictError) as raised:
        routes.batch_results(response)
    assert (raised.value.code, raised.value.request_id) == ("MAP_CHANGED", "req-2")
