"""Sessions over HTTP against the running service: create, get, update, delete, and their problems."""

import pytest
from support import GOAL, START, crosses_wall, ends, open_grid, wall

from rrtformer_client import Client, NotFoundError, RateLimitedError, UnprocessableError


def test_create_get_update_delete(client: Client) -> None:
    created = client.create_session(open_grid())
    session = created["id"]
    assert created["map_version"] == 0 and created["plan"]["status"] == "solved"
    assert ends(created["plan"]["path"]) == [START, GOAL]

    info = client.get_session(session)
    assert (info["id"], info["map_version"], info["robot"], info["goal"]) == (session, 0, START, GOAL)

    result = client.update_session(session, wall())
    assert (result["map_version"], result["replanned"], result["reason"]) == (1, True, "blocked")
    assert result["plan"]["status"] == "solved" and not crosses_wall(result["plan"]["path"])

    moved = client.update_session(session, [{"type": "goal", "position": [27.5, 2.5]}, wall(0)])
    assert moved["map_version"] == 2 and moved["reason"] == "goal_changed"
    assert moved["plan"]["path"][-1] == [27.5, 2.5]

    info = client.get_session(session)
    assert (info["map_version"], info["goal"], info["updates_applied"]) == (2, [27.5, 2.5], 3)

    client.delete_session(session)
    with pytest.raises(NotFoundError) as raised:
        client.get_session(session)
    assert raised.value.code == "NOT_FOUND"


def test_an_invalid_update_changes_nothing(client: Client) -> None:
    session = client.create_session(open_grid())["id"]
    outside = {"type": "map_patch", "x": 29, "y": 0, "width": 5, "height": 1, "data": [100] * 5}
    with pytest.raises(UnprocessableError) as raised:
        client.update_session(session, [wall(), outside])  # type: ignore[list-item]
    assert raised.value.code == "INVALID_UPDATE"
    assert raised.value.detail.startswith("updates[1]")
    assert client.get_session(session)["map_version"] == 0  # the wall of updates[0] was not applied either
    client.delete_session(session)


def test_rate_limited_updates_say_when_to_retry(client: Client) -> None:
    session = client.create_session(open_grid())["id"]
    with pytest.raises(RateLimitedError) as raised:
        for _ in range(500):  # max_update_rate is 50 a second
            client.update_session(session, {"type": "robot", "position": START})
    assert (raised.value.status, raised.value.code) == (429, "RATE_LIMITED")
    assert raised.value.retry_after == 1.0  # retry_after_s
    client.delete_session(session)


def test_an_unknown_session_is_not_found(client: Client) -> None:
    with pytest.raises(NotFoundError):
        client.delete_session("00000000-0000-4000-8000-000000000000")
