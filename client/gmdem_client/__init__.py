"""gmdem_client: the standard-library Python client of gmdemd (the gmdem job server).

``Client`` talks to the HTTP API; ``python3 -m gmdem_client`` is the command line. See client/README.md.
"""

__version__ = "0.1.0"

from .errors import (  # noqa: E402
    Conflict,
    FieldError,
    GmdemError,
    JobFailed,
    NotFound,
    ProblemError,
    ServerUnreachable,
    Unauthorized,
    ValidationError,
    WaitTimeout,
)
from .client import DEFAULT_URL, TERMINAL_STATUSES, Client, job_id_of  # noqa: E402
from .sse import Event  # noqa: E402

__all__ = [
    "__version__",
    "Client",
    "DEFAULT_URL",
    "TERMINAL_STATUSES",
    "job_id_of",
    "Event",
    "GmdemError",
    "ServerUnreachable",
    "ProblemError",
    "ValidationError",
    "NotFound",
    "Conflict",
    "Unauthorized",
    "FieldError",
    "JobFailed",
    "WaitTimeout",
]
