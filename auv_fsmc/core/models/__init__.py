"""Vehicle models. Each has `n` states, `deriv(t, x, tau, d, vc_ned)`, `nav(x)` and
`kinetic_energy(x)`; `make_model(name, vehicle)` builds one by name."""
from ..errors import ConfigError
from .fossen6dof import Fossen6DOFModel
from .paper import PaperModel

MODELS = {"paper": PaperModel, "fossen6dof": Fossen6DOFModel}


def make_model(name, vehicle):
    if name not in MODELS:
        raise ConfigError(f"model = {name!r} is not allowed: must be one of {sorted(MODELS)}")
    return MODELS[name](vehicle)
