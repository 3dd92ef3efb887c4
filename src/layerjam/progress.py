"""A progress bar for the terminal over a problem's load path (tqdm), for the command line's solves."""

from __future__ import annotations

import sys


class Progress:
    """A tqdm bar over the load path, with the elapsed time and an estimate of the time left, that appears only on
    a terminal and on solves longer than a second (CalculiX reports each converged increment)."""

    def __init__(self, label: str, problem):
        from tqdm import tqdm

        self.total = sum(abs(b - a) for a, b in zip(problem.path, problem.path[1:], strict=False))
        self.done, self.last = 0.0, 0.0
        self.bar = tqdm(total=1000, desc=label, delay=1.0, leave=False, file=sys.stderr, disable=None,
                        bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining} {postfix}")

    def __call__(self, load_factor: float, message: str = "") -> None:
        self.done += abs(load_factor - self.last)
        self.last = load_factor
        self.bar.set_postfix_str(f"α = {load_factor:.4g} {message}".strip(), refresh=True)
        self.bar.update(min(1000, int(1000 * self.done / self.total)) - self.bar.n)

    def close(self) -> None:
        self.bar.close()
