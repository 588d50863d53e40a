"""Declare a node's parameters from its core schema (auv_fsmc.core.params) with descriptors."""
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

from ..core.errors import ConfigError

_TYPES = {"bool": ParameterType.PARAMETER_BOOL, "int": ParameterType.PARAMETER_INTEGER,
          "float": ParameterType.PARAMETER_DOUBLE, "str": ParameterType.PARAMETER_STRING,
          "float_array": ParameterType.PARAMETER_DOUBLE_ARRAY, "str_array": ParameterType.PARAMETER_STRING_ARRAY}


def descriptor(spec):
    d = ParameterDescriptor(name=spec.name, type=_TYPES[spec.kind], description=spec.description,
                            read_only=spec.read_only, additional_constraints=f"must be {spec.allowed()}")
    if spec.kind == "float" and spec.lo is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.lo),
                                                     to_value=float(spec.hi if spec.hi is not None else 1e300))]
    elif spec.kind == "int" and spec.lo is not None:
        d.integer_range = [IntegerRange(from_value=int(spec.lo), to_value=int(spec.hi), step=1)]
    return d


def declare_schema(node, schema):
    """Declare every parameter of `schema` on `node`; return the validated values.

    Raises ConfigError naming the parameter, the value and what is allowed."""
    values = {}
    for spec in schema:
        default = spec.default
        if isinstance(default, list) and not default:   # an empty array has no type of its own
            from rclpy.parameter import Parameter
            default = Parameter.Type.STRING_ARRAY if spec.kind == "str_array" else Parameter.Type.DOUBLE_ARRAY
        try:
            p = node.declare_parameter(spec.name, default, descriptor(spec))
        except InvalidParameterTypeException as exc:
            raise ConfigError(f"parameter {spec.name} has the wrong type ({exc}): must be {spec.allowed()}"
                              + (" (write floats with a decimal point, e.g. 50.0)" if "DOUBLE" in str(exc) else "")
                              ) from None
        except InvalidParameterValueException as exc:
            given = getattr(node, "_parameter_overrides", {}).get(spec.name)
            if given is not None:
                spec.check(given.value)  # raises our message: name, value, allowed range
            raise ConfigError(f"parameter {spec.name} is not allowed ({exc}): must be {spec.allowed()}") from None
        value = p.value if p.value is not None else spec.default
        values[spec.name] = spec.check(list(value) if isinstance(value, (tuple, bytes, bytearray)) or
                                       type(value).__name__ == "array" else value)
    return values


def check_update(schema, params):
    """For a set-parameters callback: (ok, reason, {name: value}) for a list of rclpy Parameters."""
    specs = {s.name: s for s in schema}
    out = {}
    for p in params:
        spec = specs.get(p.name)
        if spec is None:
            continue  # ROS's own parameters (use_sim_time, ...)
        value = list(p.value) if spec.kind == "float_array" and p.value is not None else p.value
        try:
            out[p.name] = spec.check(value)
        except ConfigError as exc:
            return False, str(exc), {}
    return True, "", out
