"""The ``--aero KEY=VALUE`` option of the subcommands that run a model's aerodynamics
(``wingbeat``, ``hover``, ``trim``, ``hover-control``, ``cockatoo``): any ``[aerodynamics]`` key of the model
file, set on the loaded model by :meth:`flight_systems.models.model.Model.with_aerodynamics`
and validated as the file is (README, "Aerodynamic terms", lists the keys).

VALUE is read as a boolean (true, false), an integer, a number, a JSON list ([1, 0, 0]) or
else a name; numbers are in SI units. Building the parser imports nothing beyond argparse.
"""

from __future__ import annotations

SOURCE = "set on the command line (--aero)"


def add_aero_option(parser):
    parser.add_argument("--aero", action="append", metavar="KEY=VALUE", default=[],
                        help="set an [aerodynamics] key of the model (repeatable), e.g. "
                        "--aero induced=none --aero circulation_lag=wagner --aero "
                        "wake_iterations=200; numbers in SI units; keys: README, "
                        "'Aerodynamic terms'")


def parse_value(text: str):
    """A --aero VALUE: true/false, an int, a float, a JSON list, or the text itself."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    if text.strip().startswith("["):
        import json
        try:
            return json.loads(text)
        except json.JSONDecodeError:
            raise ValueError(f"--aero value {text!r} is not allowed: a list must be JSON, "
                             "e.g. [1, 0, 0]") from None
    return text.strip()


def aero_keys(items) -> dict:
    """{key: value} of the --aero items, or ValueError naming a malformed one."""
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise ValueError(f"--aero {item!r} is not allowed: give KEY=VALUE, e.g. "
                             "--aero induced=none")
        out[key.strip()] = parse_value(value)
    return out


def with_aero(model, items):
    """``model`` (a :class:`~flight_systems.models.model.Model`) with the --aero items set;
    the model itself when there are none."""
    keys = aero_keys(items)
    if not keys:
        return model
    try:
        return model.with_aerodynamics(source=SOURCE, **keys)
    except ValueError as exc:
        raise ValueError(f"--aero: {exc}") from None
