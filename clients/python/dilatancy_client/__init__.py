"""dilatancy_client: the Python client of the dilatancy sweep service.

    from dilatancy_client import Client, log
    c = Client("http://127.0.0.1:8080")
    s = c.submit("demo", pressure=[2e-3], gamma=log(1e-4, 1e-1, 4), mu=[0.1, 1.0], preset="draft")
    c.wait(s)
    rows = c.results(sweep=s["id"])          # a list of dicts; rows.to_pandas() with pandas

The routes and every field: server/API.md. Standard library only; tqdm (progress bars) and
pandas (to_pandas) are used when installed. The command line: python3 -m dilatancy_client --help.
"""

from .client import (
    TERMINAL_STATES,
    Client,
    DilatancyError,
    Event,
    Results,
    ServerUnreachable,
    WaitTimeout,
    linear,
    log,
)

__version__ = "0.1.0"

__all__ = [
    "Client",
    "DilatancyError",
    "ServerUnreachable",
    "WaitTimeout",
    "Results",
    "Event",
    "log",
    "linear",
    "TERMINAL_STATES",
    "__version__",
]
