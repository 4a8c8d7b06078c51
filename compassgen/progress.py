"""Progress lines on stderr for long runs (`\\r`-terminated ones overwrite themselves)."""
from __future__ import annotations

import sys
import time

# A step shows progress only once it has run this long (short steps stay silent).
QUIET_SECONDS = 2.0
# At most one update line per this many seconds.
UPDATE_SECONDS = 0.5


def progress_message(message: str, tag: str = "compassgen", end: str = "\n") -> None:
    print(f"\r[{tag}] {message}", end=end, file=sys.stderr, flush=True)


class Progress:
    """A counter with an estimate for one long step: silent for its first QUIET_SECONDS,
    then `[tag] label: done/total (pct), elapsed, about N s left` overwriting itself, and a
    final line when it ends. total may change (None: no estimate, the counter only)."""

    def __init__(self, label: str, total: int | None = None, tag: str = "compassgen", clock=time.monotonic):
        self.label = label
        self.total = total
        self.tag = tag
        self.clock = clock
        self.started = clock()
        self.last = None
        self.shown = False
        self.done = 0

    def update(self, done: int, total: int | None = None, detail: str = "") -> None:
        self.done = done
        if total is not None:
            self.total = total
        now = self.clock()
        elapsed = now - self.started
        if elapsed < QUIET_SECONDS or (self.last is not None and now - self.last < UPDATE_SECONDS):
            return
        self.last = now
        self.shown = True
        progress_message(self._line(elapsed, detail), self.tag, end="")

    def close(self, detail: str = "") -> None:
        """End the step: if anything was shown, a final line with the total time."""
        if self.shown:
            elapsed = self.clock() - self.started
            progress_message(f"{self.label}: done in {elapsed:.1f} s{'; ' + detail if detail else ''}", self.tag)

    def _line(self, elapsed: float, detail: str) -> str:
        count = f"{self.done}" if not self.total else f"{self.done}/{self.total} ({100.0 * self.done / self.total:.0f} %)"
        estimate = ""
        if self.total and 0 < self.done < self.total:
            estimate = f", about {elapsed * (self.total - self.done) / self.done:.0f} s left"
        return f"{self.label}: {count}, {elapsed:.0f} s{estimate}{'; ' + detail if detail else ''}   "

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
