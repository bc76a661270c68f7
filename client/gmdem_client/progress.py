"""Progress display on stderr: a one-line bar on a terminal, throttled plain lines otherwise."""

from __future__ import annotations

import os
import shutil
import sys
import time
from typing import TextIO

__all__ = ["ProgressBar", "format_duration", "NullProgress"]


def format_duration(seconds: float | None) -> str:
    """``83`` -> ``"1:23"``, ``3725`` -> ``"1:02:05"``, ``None`` -> ``"--:--"``."""
    if seconds is None or seconds != seconds or seconds < 0 or seconds == float("inf"):
        return "--:--"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class NullProgress:
    """Shows nothing (``progress=False``)."""

    def update(self, **_kw) -> None:
        pass

    def close(self, final: str | None = None) -> None:
        pass


class ProgressBar:
    """Draws ``label [#####-----]  42.0%  step 12345  ETA 1:23  message``.

    On a tty the line is redrawn in place (``\\r``) at most ``tty_interval`` seconds apart; otherwise a plain
    line is printed when the status changes, or at most every ``plain_interval`` seconds. The ETA is the
    server's estimate (``eta_s``) where it gives one, else extrapolated from the rate of progress since the
    first update.
    """

    def __init__(
        self,
        label: str = "",
        stream: TextIO | None = None,
        tty: bool | None = None,
        tty_interval: float = 0.1,
        plain_interval: float = 5.0,
        clock=time.monotonic,
    ):
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        if tty is None:
            try:
                tty = self.stream.isatty() and os.environ.get("TERM", "") != "dumb"
            except (AttributeError, ValueError):
                tty = False
        self.tty = tty
        self.tty_interval = tty_interval
        self.plain_interval = plain_interval
        self.clock = clock
        self._t0: float | None = None
        self._f0 = 0.0
        self._last_draw = -1e18
        self._last_status: str | None = None
        self._drawn = False
        self.fraction = 0.0
        self.step: int | None = None
        self.status = ""
        self.message = ""
        self.server_eta: float | None = None
        self._server_eta_at = 0.0

    def eta(self) -> float | None:
        if self.server_eta is not None:
            return max(0.0, self.server_eta - (self.clock() - self._server_eta_at))
        if self._t0 is None:
            return None
        done = self.fraction - self._f0
        elapsed = self.clock() - self._t0
        if done <= 1e-9 or elapsed <= 0:
            return None
        return elapsed * (1.0 - self.fraction) / done

    def line(self, width: int = 80) -> str:
        f = min(max(self.fraction, 0.0), 1.0)
        parts = []
        if self.label:
            parts.append(self.label)
        if self.tty:
            n = 24
            k = int(round(f * n))
            parts.append("[" + "#" * k + "-" * (n - k) + "]")
        parts.append(f"{100 * f:5.1f}%")
        if self.status and self.status != "running":
            parts.append(self.status)
        if self.step is not None:
            parts.append(f"step {self.step}")
        if self.status in ("", "running") and 0 < f < 1:
            parts.append("ETA " + format_duration(self.eta()))
        if self.message:
            parts.append(self.message)
        text = "  ".join(parts)
        if self.tty and len(text) > width - 1:
            text = text[: max(width - 4, 10)] + "..."
        return text

    def update(self, fraction: float | None = None, step: int | None = None, status: str | None = None,
               message: str | None = None, force: bool = False, eta_s: float | None = None) -> None:
        now = self.clock()
        if isinstance(eta_s, (int, float)) and not isinstance(eta_s, bool) and eta_s >= 0:
            self.server_eta, self._server_eta_at = float(eta_s), now
        if fraction is not None:
            try:
                fraction = float(fraction)
            except (TypeError, ValueError):
                fraction = None
        if fraction is not None:
            if self._t0 is None or fraction < self._f0:
                self._t0, self._f0 = now, fraction
            self.fraction = fraction
        if step is not None:
            self.step = int(step)
        if message is not None:
            self.message = message
        changed = status is not None and status != self._last_status
        if status is not None:
            self.status = status
        if self.tty:
            if force or changed or now - self._last_draw >= self.tty_interval:
                self._draw_tty(now)
        else:
            if force or changed or now - self._last_draw >= self.plain_interval:
                self._last_status = self.status
                self._last_draw = now
                self.stream.write(self.line() + "\n")
                self.stream.flush()
        self._last_status = self.status

    def _draw_tty(self, now: float) -> None:
        width = shutil.get_terminal_size((80, 24)).columns
        self.stream.write("\r" + self.line(width).ljust(width - 1))
        self.stream.flush()
        self._last_draw = now
        self._drawn = True

    def close(self, final: str | None = None) -> None:
        """End the display; ``final`` (e.g. "succeeded") is shown as the last state."""
        if final is not None:
            self.status = final
            if final == "succeeded":
                self.fraction = 1.0
        if self.tty:
            self._draw_tty(self.clock())
            self.stream.write("\n")
        elif final is not None:
            self.stream.write(self.line() + "\n")
        self.stream.flush()
