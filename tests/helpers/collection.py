"""A pytest plugin for tests/test_coverage_map.py: `-p tests.helpers.collection` writes
every collected test as one JSON line (node id, the fixtures it requests, transitively)
to the file named by $COMPASSGEN_COLLECTION_FILE."""
from __future__ import annotations

import json
import os

ENV = "COMPASSGEN_COLLECTION_FILE"


def pytest_collection_finish(session) -> None:
    path = os.environ.get(ENV)
    if not path:
        return
    with open(path, "w", encoding="utf-8") as out:
        for item in session.items:
            fixtures = sorted(getattr(item, "fixturenames", ()))
            out.write(json.dumps({"nodeid": item.nodeid, "fixtures": fixtures}) + "\n")
