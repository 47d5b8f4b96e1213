"""Map objects built from files: a ROS ``map_server`` map (YAML + PGM or PNG) as an ``image`` map."""

import base64
import re
from pathlib import Path
from typing import Union

from .models import ImageSpec

_IMAGE_KEY = re.compile(r"^image\s*:\s*(?P<value>.*?)\s*$", re.MULTILINE)


def map_from_pgm_yaml(yaml_path: Union[str, Path]) -> ImageSpec:
    """The ``image`` map of a map_server YAML file and the image it names.

    The image (PGM or PNG) is read from the ``image:`` path, relative to the
    YAML file's folder as map_server resolves it; the YAML text goes along
    as it is, so the service reads ``resolution``, ``origin``, ``negate``,
    the thresholds and ``mode`` exactly as nav2's map_server does. Raises
    ``ValueError`` when the YAML has no top-level ``image:`` key and
    ``OSError`` when a file cannot be read.
    """
    yaml_file = Path(yaml_path)
    text = yaml_file.read_text(encoding="utf-8")
    found = _IMAGE_KEY.search(text)
    if found is None:
        raise ValueError(f"{yaml_file}: no top-level `image:` key (a map_server YAML names its image)")
    name = _scalar(found.group("value"))
    if not name:
        raise ValueError(f"{yaml_file}: the `image:` key is empty")
    image = Path(name)
    if not image.is_absolute():
        image = yaml_file.parent / image
    return {"format": "image", "image_base64": base64.b64encode(image.read_bytes()).decode("ascii"), "yaml": text}


def _scalar(value: str) -> str:
    """A YAML scalar on one line: the quoted text, or the plain text up to a `` #`` comment."""
    if value[:1] in ("'", '"'):
        end = value.find(value[0], 1)
        if end > 0:
            return value[1:end]
    return value.split(" #", 1)[0].strip()
