"""The two papers' experiments, rerun: figures plus ``claims.md`` (``ilc-gym reproduce``).

``PAPERS`` maps ``"paper-000"`` and ``"paper-002"`` to their modules; each has a
``Settings`` dataclass (the open choices and run lengths, ``.quick()`` for a smoke test) and
``run(out, settings=None, *, progress=False) -> Path`` (the path of ``claims.md``).
"""

from ilc_gym.reproduce import paper_000, paper_002
from ilc_gym.reproduce.claims import Claim, Reading, write_claims

PAPERS = {"paper-000": paper_000, "paper-002": paper_002}

__all__ = ["PAPERS", "Claim", "Reading", "paper_000", "paper_002", "write_claims"]
