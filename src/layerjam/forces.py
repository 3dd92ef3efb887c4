"""The internal forces and integrals along s now live in `statics`; this module keeps their old import path
(layers/ and design/ import it)."""

from .statics import centre_line, cumulative, internal_forces, outboard, point_outboard, point_section

__all__ = ["centre_line", "cumulative", "internal_forces", "outboard", "point_outboard", "point_section"]
