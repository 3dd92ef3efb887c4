"""layerjam explore: a local web app on the real models (docs/explore.md).

`layerjam explore [CASE]` serves it (`launch.serve`); `layerjam.explore(problem)` shows it in Jupyter
(`notebook`). The module itself is callable, as `layerjam.explore(...)`, because importing this subpackage makes
`layerjam.explore` name it rather than the function of the same name in layerjam/__init__.py.
"""

from __future__ import annotations

import sys
import types

from .launch import Running, serve


def notebook(problem=None, host: str = "127.0.0.1", port: int = 0, height: int = 900) -> Running:
    """Serve the explorer in a background thread and return it; Jupyter shows it as an IFrame. `problem`: None
    (a gripper finger), a preset name, a case-file path, a case-file mapping, a Case or a Problem."""
    return Running(problem, host=host, port=port, height=height)


class _CallableModule(types.ModuleType):
    def __call__(self, problem=None, **kw) -> Running:
        return notebook(problem, **kw)


sys.modules[__name__].__class__ = _CallableModule

__all__ = ["Running", "notebook", "serve"]
