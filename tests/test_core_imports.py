"""The core (problem, result, the three models' solvers) imports and solves with numpy and scipy alone."""

import subprocess
import sys

BLOCKER = """
import builtins, sys
real = builtins.__import__
def guarded(name, *args, **kwargs):
    if name.split(".")[0] in {"pint", "matplotlib", "click", "tqdm"}:
        raise ImportError("blocked: " + name)
    return real(name, *args, **kwargs)
builtins.__import__ = guarded
import layerjam as lj
from layerjam.cljm import CljmOptions
from layerjam.layers import LayersOptions
import layerjam.fea
problem = lj.paper_fea(10, 4.0, stations=(10.0,), profile_load_factors=(1.0,))
r = lj.solve(problem, "cljm", CljmOptions(formulation="consistent", discrete_layers=True))
s = lj.solve(problem, "layers", LayersOptions(elements=40))
print(round(r.tip_dy[-1], 3), round(s.tip_dy[-1], 2))
"""


def test_core_needs_only_numpy_and_scipy():
    proc = subprocess.run([sys.executable, "-c", BLOCKER], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    cljm, layers = map(float, proc.stdout.split())
    assert cljm < 0 and layers < 0
