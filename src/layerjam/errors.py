"""Exceptions of layerjam: every message is one line that says what is wrong and how to fix it."""


def shown(value, limit: int = 60) -> str:
    """repr(value) cut to `limit` characters, for messages that must stay one short line."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit - 1]}…"


class LayerjamError(Exception):
    """Base class of the package's own errors."""


class InputError(LayerjamError, ValueError):
    """An input value is invalid; the message names the field, the value and what is allowed."""

    def __init__(self, field: str, message: str):
        self.field = field
        text = f"{field} {message}" if field else message
        super().__init__("".join(c if c.isprintable() else repr(c)[1:-1] for c in text))  # one line, always


class UnsupportedFeatureError(InputError):
    """A model was asked to solve a problem with a feature it does not support."""

    def __init__(self, model: str, feature: str, hint: str = ""):
        self.model = model
        self.feature = feature
        tail = f"; {hint}" if hint else ""
        super().__init__("", f"model '{model}' does not support {feature}{tail}")


class SolverError(LayerjamError, RuntimeError):
    """A solver could not go on; says which model, the load factor reached, why and what to change.
    `partial`: the Result up to the last solved step, where the solver can give it (else None)."""

    def __init__(self, model: str, load_factor: float, reason: str, hint: str = "", partial=None):
        self.model = model
        self.partial = partial
        self.load_factor = load_factor
        self.reason = reason
        tail = f"; {hint}" if hint else ""
        super().__init__(f"model '{model}' stopped at load factor {load_factor:.6g}: {reason}{tail}")
