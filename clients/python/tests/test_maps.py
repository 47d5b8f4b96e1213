"""``map_from_pgm_yaml``: which image it reads and what it sends; ``map_ref`` and the stored maps' conditions."""

import base64
from pathlib import Path

import pytest
from support import REPO_ROOT

from rrtformer_client import map_from_pgm_yaml, map_ref, routes


def test_the_repository_map() -> None:
    yaml = REPO_ROOT / "assets/maps/nav2/tb3_sandbox.yaml"
    spec = map_from_pgm_yaml(yaml)
    assert spec["format"] == "image"
    assert base64.b64decode(spec["image_base64"]) == (yaml.parent / "tb3_sandbox.pgm").read_bytes()
    assert spec["yaml"] == yaml.read_text()


@pytest.mark.parametrize(
    "line",
    ["image: maps/room.pgm", "image: 'maps/room.pgm'", 'image: "maps/room.pgm"', "image: maps/room.pgm  # the room"],
)
def test_the_image_is_found_relative_to_the_yaml(tmp_path: Path, line: str) -> None:
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps/room.pgm").write_bytes(b"P5\n2 1\n255\n\x00\xfe")
    (tmp_path / "room.yaml").write_text(f"resolution: 0.1\n{line}\norigin: [0, 0, 0]\n")
    spec = map_from_pgm_yaml(str(tmp_path / "room.yaml"))
    assert base64.b64decode(spec["image_base64"]) == b"P5\n2 1\n255\n\x00\xfe"


def test_an_absolute_image_path(tmp_path: Path) -> None:
    image = tmp_path / "elsewhere.png"
    image.write_bytes(b"\x89PNG")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub/map.yaml").write_text(f"image: {image}\nresolution: 0.05\n")
    assert base64.b64decode(map_from_pgm_yaml(tmp_path / "sub/map.yaml")["image_base64"]) == b"\x89PNG"


def test_a_yaml_without_an_image(tmp_path: Path) -> None:
    (tmp_path / "map.yaml").write_text("resolution: 0.05\n  image: nested.pgm\n")
    with pytest.raises(ValueError, match="no top-level `image:`"):
        map_from_pgm_yaml(tmp_path / "map.yaml")


def test_a_map_reference() -> None:
    assert map_ref("warehouse") == {"id": "warehouse"}
    assert map_ref("warehouse", "ab12") == {"id": "warehouse", "digest": "ab12"}


@pytest.mark.parametrize(
    ("value", "sent"),
    [
        ("ab12", '"ab12"'),  # a digest, as MapInfo has it: quoted
        (" ab12 ", '"ab12"'),
        ("*", "*"),
        ('"ab12"', '"ab12"'),  # already an entity tag (the ETag header's form)
        ('"a", "b"', '"a", "b"'),
        ('W/"a"', 'W/"a"'),
    ],
)
def test_conditions_quote_a_digest_and_pass_tags_as_they_are(value: str, sent: str) -> None:
    assert routes.conditions(if_match=value) == {"If-Match": sent}
    assert routes.conditions(if_none_match=value) == {"If-None-Match": sent}
    assert routes.conditions() == {}
