"""Error answers that the running service does not give on demand: non-problem bodies, dates."""

import json
from datetime import datetime, timedelta, timezone
from email.utils import format_datetime
from typing import Dict

import httpx
import pytest

from rrtformer_client import RrtformerError, ServiceUnavailableError, routes


def _answer(status: int, body: bytes, headers: Dict[str, str]) -> httpx.Response:
    return httpx.Response(status, content=body, headers=headers, request=httpx.Request("POST", "http://x/v1/plan"))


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
