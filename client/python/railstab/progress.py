"""The progress display of :meth:`railstab.Client.run` (to stderr, like the CLI's)."""
from __future__ import annotations

import sys
from typing import Optional, TextIO

from .models import Event, ParetoFront, Progress, StateChange

__all__ = ["ProgressPrinter"]


class ProgressPrinter:
    """Prints a job's events as progress: a bar on a terminal, plain lines otherwise.

    Plain lines come at every state change, every 10 % of progress and, for
    an optimisation, every generation (``generation 3/4, 80 evaluations,
    front 5, hv 1.940e-04, 0.4 s``).
    """

    def __init__(self, job_id: str, generations: Optional[int] = None,
                 stream: Optional[TextIO] = None) -> None:
        self.job_id = job_id
        self.generations = generations
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_decile = -1
        self._bar_open = False

    def _line(self, text: str) -> None:
        if self._bar_open:
            self.stream.write("\n")
            self._bar_open = False
        self.stream.write(text + "\n")
        self.stream.flush()

    def __call__(self, event: Event) -> None:
        if isinstance(event, StateChange):
            text = f"job {self.job_id} {event.state}"
            self._line(text + (f": {event.message}" if event.message else ""))
        elif isinstance(event, ParetoFront):
            of = f"/{self.generations}" if self.generations is not None else ""
            self._line(f"generation {event.generation}{of}, {event.evaluations} evaluations, "
                       f"front {len(event.points)}, hv {event.hypervolume:.3e}, "
                       f"{event.elapsed_s:.1f} s")
        elif isinstance(event, Progress):
            percent = 100.0 * event.fraction
            if self.tty:
                filled = int(round(event.fraction * 30))
                self.stream.write(f"\r[{'#' * filled}{' ' * (30 - filled)}] {percent:5.1f} %  "
                                  f"eta {event.eta_s:.1f} s ")
                self.stream.flush()
                self._bar_open = True
            else:
                decile = int(event.fraction * 10 + 1e-9)
                if decile > self._last_decile:
                    self._last_decile = decile
                    self._line(f"progress {percent:.0f} %, eta {event.eta_s:.1f} s, "
                               f"elapsed {event.elapsed_s:.1f} s")
