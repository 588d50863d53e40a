"""Contract checks per role (plant, guidance, controller) that a vehicle driver or another
implementation of a role can run against its own node: `contract_check ROLE`."""
from .checks import ROLES, run_checks

__all__ = ["ROLES", "run_checks"]
