"""Map objects: a ROS ``map_server`` map (YAML + PGM or PNG) read into an ``image`` map, and the
reference to a map stored with ``put_map`` that a plan, batch or session sends instead of the map."""

import base64
import re
from pathlib import Path
from typing import Optional, Union

from .models import ImageSpec, MapRef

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


def map_ref(map_id: str, digest: Optional[str] = None) -> MapRef:
    """``{"id": map_id}``: the map stored under ``map_id``, in place of a map in a plan, batch or session.

    With ``digest`` (the ``digest`` that ``put_map`` or ``get_map`` answered)
    the service plans only on that version of the map: one replaced since
    raises ``ConflictError`` (409 ``MAP_CHANGED``). Without it, the map stored
    under the id now is used. An unknown id raises ``NotFoundError``
    (404 ``MAP_NOT_FOUND``).
    """
    if digest is None:
        return {"id": map_id}
    return {"id": map_id, "digest": digest}


def _scalar(value: str) -> str:
    """A YAML scalar on one line: the quoted text, or the plain text up to a `` #`` comment."""
    if value[:1] in ("'", '"'):
        end = value.find(value[0], 1)
        if end > 0:
            return value[1:end]
    return value.split(" #", 1)[0].strip()
