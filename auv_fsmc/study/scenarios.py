"""The study's scenarios (config/study.yaml): loaded, validated and run once per mode.

A scenario is a base params file plus overrides per node, validated as the nodes validate
their parameters, so a typo in the study file fails with the name of what is wrong.
"""
import re
from dataclasses import dataclass, field


from ..core.control import MODES
from ..core.config_file import read_yaml
from ..core.errors import ConfigError, check_keys
from ..core.guidance import Reference
from ..core.params import flatten
from ..core.paths import config_dir
from ..core.scenario import Scenario
from ..core.simulator import simulate, simulate_hold

RUNNERS = ("ros", "core", "hold")
_KEYS = {"name", "title", "text", "params", "runner", "campaign", "overrides", "hold"}
_HOLD_KEYS = ("psi_d", "z_d", "u_d", "duration", "t_transient")


@dataclass
class StudyScenario:
    name: str
    title: str
    text: str
    params: str
    runner: str
    campaign: int
    overrides: dict = field(default_factory=dict)     # node -> {dotted name: value}
    hold: dict | None = None

    def scenario(self, mode, extra=None):
        """The validated Scenario of this study scenario for controller `mode` (extra: more overrides)."""
        ov = {node: dict(v) for node, v in self.overrides.items()}
        ov.setdefault("fsmc_controller", {})["mode"] = mode
        for node, v in (extra or {}).items():
            ov.setdefault(node, {}).update(v)
        return Scenario.from_params_file(config_dir() / self.params, ov)

    def run_core(self, mode):
        """(SimResult, metrics) of one run through the core (runner core or hold)."""
        sc = self.scenario(mode)
        if self.runner == "hold":
            h = self.hold
            res = simulate_hold(sc, Reference(0.0, h["psi_d"], 0.0, h["z_d"], 0.0, h["u_d"]), h["duration"])
            return res, res.metrics(t_transient=h["t_transient"])
        res = simulate(sc)
        return res, res.metrics()


def load(path=None):
    """(seed, [StudyScenario]) of the study file (default config/study.yaml)."""
    path = path or config_dir() / "study.yaml"
    doc = read_yaml(path, "study file")
    if not isinstance(doc, dict) or not isinstance(doc.get("scenarios"), list):
        raise ConfigError(f"{path}: needs a 'scenarios' list")
    out, names = [], set()
    for i, s in enumerate(doc["scenarios"]):
        where = f"{path}: scenario {i + 1}"
        if not isinstance(s, dict):
            raise ConfigError(f"{where} is not a mapping")
        check_keys(s, dict.fromkeys(_KEYS), f"{where} ({s.get('name')})")
        for key in ("name", "title", "params", "runner"):
            if not isinstance(s.get(key), str) or not s[key]:
                raise ConfigError(f"{where}: '{key}' must be a non-empty string")
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", s["name"]) or s["name"] in (".", ".."):
            raise ConfigError(f"{where}: name {s['name']!r} is not allowed: letters, digits, '_', '.' and '-' only "
                              "(it names the scenario's files)")
        if s["name"] in names:
            raise ConfigError(f"{where}: name {s['name']!r} is used twice")
        names.add(s["name"])
        if s["runner"] not in RUNNERS:
            raise ConfigError(f"{where} ({s['name']}): runner = {s['runner']!r} is not one of {list(RUNNERS)}")
        n = s.get("campaign", 0)
        if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n <= 100000:
            raise ConfigError(f"{where} ({s['name']}): campaign = {n!r} is not an integer in 0-100000")
        ov = s.get("overrides") or {}
        if not isinstance(ov, dict) or not all(isinstance(v, dict) for v in ov.values()):
            raise ConfigError(f"{where} ({s['name']}): overrides must map node names to parameters")
        if "mode" in (ov.get("fsmc_controller") or {}):
            raise ConfigError(f"{where} ({s['name']}): fsmc_controller mode is not set here: every mode "
                              f"({', '.join(MODES)}) flies every scenario")
        hold = s.get("hold")
        if (s["runner"] == "hold") != (hold is not None):
            raise ConfigError(f"{where} ({s['name']}): 'hold' is needed by runner hold, and only there")
        if hold is not None:
            bad = [k for k in _HOLD_KEYS if not isinstance(hold.get(k), (int, float)) or isinstance(hold.get(k), bool)]
            if bad or set(hold) - set(_HOLD_KEYS):
                raise ConfigError(f"{where} ({s['name']}): hold needs the numbers {list(_HOLD_KEYS)}, got {hold}")
            hold = {k: float(v) for k, v in hold.items()}
        sc = StudyScenario(s["name"], s["title"], str(s.get("text", "")).strip(), s["params"], s["runner"], n,
                           {node: flatten(v) for node, v in ov.items()}, hold)
        try:
            sc.scenario(MODES[0])        # validates the file and every override now, not mid-study
        except (ConfigError, OSError) as exc:
            raise ConfigError(f"{where} ({s['name']}): {exc}") from exc
        out.append(sc)
    seed = doc.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"{path}: seed = {seed!r} is not a non-negative integer")
    return seed, out
