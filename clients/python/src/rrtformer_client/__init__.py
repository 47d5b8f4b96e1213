"""Python client of the rrtformer planning service.

``Client`` (sync) and ``AsyncClient`` call the HTTP routes, ``AsyncClient.stream``
follows a session's WebSocket, ``map_from_pgm_yaml`` turns a map_server map
into a request's map, ``models`` has the typed bodies and ``errors`` the
problem objects raised as exceptions. Stored maps (``put_map``, ``map_ref``)
and batches (``plan_batch``) are calls of both clients.
"""

from .async_client import AsyncClient
from .client import Client
from .errors import (
    BadRequestError,
    ConflictError,
    NotFoundError,
    PreconditionFailedError,
    RateLimitedError,
    RrtformerError,
    ServiceUnavailableError,
    StreamClosedError,
    StreamUpdateError,
    UnauthorizedError,
    UnprocessableError,
)
from .maps import map_from_pgm_yaml, map_ref
from .stream import Backoff, SessionStream

__version__ = "0.1.0"

__all__ = [
    "AsyncClient",
    "Backoff",
    "BadRequestError",
    "Client",
    "ConflictError",
    "NotFoundError",
    "PreconditionFailedError",
    "RateLimitedError",
    "RrtformerError",
    "ServiceUnavailableError",
    "SessionStream",
    "StreamClosedError",
    "StreamUpdateError",
    "UnauthorizedError",
    "UnprocessableError",
    "map_from_pgm_yaml",
    "map_ref",
]
