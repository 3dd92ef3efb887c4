"""From measurements to designs: calibrate a case against measured curves (`fit`) and explore designs
(`sweep`). pandas, dask and pyarrow (the `design` extra) are imported only inside the functions that need them."""

from __future__ import annotations


def fit(*args, **kwargs):
    """See `layerjam.design.fitting.fit`."""
    from .fitting import fit as _fit

    return _fit(*args, **kwargs)


def sweep(*args, **kwargs):
    """See `layerjam.design.sweeping.sweep`."""
    from .sweeping import sweep as _sweep

    return _sweep(*args, **kwargs)


__all__ = ["fit", "sweep"]
