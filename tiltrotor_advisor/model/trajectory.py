"""One Trajectory: states and controls by name against time, as the optimiser returns it, the plan keeps it,
the advisor publishes it, the simulator flies it and the bag analysis reads it back.

Its columns are the fields of tiltrotor_msgs/TrajectoryPoint, in the units people read (ft, ft/s, deg, kn,
hp); time runs from the trajectory's own start (the end of the pilot delay).  ``state_at`` and
``control_at`` give the model's vectors (dynamics.STATE_NAMES, CONTROL_NAMES in ft, ft/s, rad, lb, in).
In JSON every column is written under its name and, for the five whose name was a paper symbol before
(theta_deg, q_deg_s, omega_rad_s, h_ft, x_ft), under that name too: `tiltrotor solve --json` keeps the
keys it has always had.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .parameters import ParameterError


@dataclass(frozen=True)
class Column:
    name: str
    unit: str
    description: str
    json_alias: str = ""  # the name this column also carries in JSON, for the programs that read it so


COLUMNS = (
    Column("w_ft_s", "ft/s", "body-axis velocity, positive down (w)"),
    Column("u_ft_s", "ft/s", "body-axis velocity, forward (u)"),
    Column("pitch_deg", "deg", "pitch attitude (theta)", "theta_deg"),
    Column("pitch_rate_deg_s", "deg/s", "pitch rate (q)", "q_deg_s"),
    Column("rotor_speed_rad_s", "rad/s", "rotor speed (Omega)", "omega_rad_s"),
    Column("height_ft", "ft", "height of the wheels above the runway (h)", "h_ft"),
    Column("distance_ft", "ft", "distance from brake release (x)", "x_ft"),
    Column("thrust_lb", "lb", "thrust of one rotor (T)"),
    Column("stick_in", "in", "longitudinal stick (s)"),
    Column("nacelle_deg", "deg", "nacelle angle, 90 = helicopter (i_n)"),
    Column("airspeed_kn", "kn", "airspeed (V)"),
    Column("power_required_hp", "hp", "power required by both rotors (P_r)"),
    Column("power_available_hp", "hp", "power the engines can deliver (P_a, eq. 18)"),
    Column("thrust_coefficient", "-", "thrust coefficient at the current rotor speed (C_T, eq. 21)"),
    Column("power_fraction", "-", "share of P_a the engines deliver (1 = all of it; less only in a rejection)"),
)
COLUMN_NAMES = tuple(c.name for c in COLUMNS)
STATE_COLUMNS = COLUMN_NAMES[:7]  # the model's seven states, in the order of dynamics.STATE_NAMES
CONTROL_COLUMNS = ("thrust_lb", "stick_in", "nacelle_deg")  # dynamics.CONTROL_NAMES
REQUIRED = STATE_COLUMNS + CONTROL_COLUMNS
_ANGLES = {"pitch_deg", "pitch_rate_deg_s", "nacelle_deg"}  # degrees here, radians in the model
_BY_ALIAS = {c.json_alias: c.name for c in COLUMNS if c.json_alias}


class TrajectoryError(ParameterError):
    """A trajectory that cannot be used: the message says which column or time and why."""


class Trajectory:
    """Columns of numbers against ``time_s`` (from 0, strictly increasing); REQUIRED columns always present."""

    def __init__(self, time_s, columns: dict):
        try:
            time_s = np.asarray(time_s, dtype=float).ravel()
            values = {name: np.asarray(value, dtype=float).ravel() for name, value in columns.items()}
        except (TypeError, ValueError) as error:
            raise TrajectoryError(f"trajectory columns must be numbers: {error}") from None
        unknown = sorted(set(values) - set(COLUMN_NAMES))
        if unknown:
            raise TrajectoryError(f"trajectory has unknown columns {', '.join(unknown)} (known: "
                                  f"{', '.join(COLUMN_NAMES)})")
        missing = [name for name in REQUIRED if name not in values]
        if missing:
            raise TrajectoryError(f"trajectory lacks {', '.join(missing)} (needs time_s, {', '.join(REQUIRED)})")
        n = len(time_s)
        wrong = [name for name, value in values.items() if len(value) != n]
        if n < 2 or wrong:
            raise TrajectoryError(f"trajectory columns must all have the length of time_s, at least 2: time_s has "
                                  f"{n}" + (f", {', '.join(wrong)} differ" if wrong else ""))
        bad = [name for name, value in {"time_s": time_s, **values}.items() if not np.all(np.isfinite(value))]
        if bad:
            raise TrajectoryError(f"trajectory {', '.join(bad)} hold non-finite values")
        if time_s[0] != 0.0 or np.any(np.diff(time_s) <= 0.0):
            raise TrajectoryError(f"trajectory time_s must start at 0 and increase strictly (from {time_s[0]:g} "
                                  f"to {time_s[-1]:g} s)")
        self.time_s = time_s
        self._columns = {name: values[name] for name in COLUMN_NAMES if name in values}
        for value in (self.time_s, *self._columns.values()):
            value.setflags(write=False)

    # --- by name ---------------------------------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._columns[name]
        except KeyError:
            raise KeyError(f"trajectory has no column {name!r} (it has {', '.join(self._columns)})") from None

    def __contains__(self, name: str) -> bool:
        return name in self._columns

    def __len__(self) -> int:
        return len(self.time_s)

    def __eq__(self, other) -> bool:
        return (isinstance(other, Trajectory) and np.array_equal(self.time_s, other.time_s)
                and self._columns.keys() == other._columns.keys()
                and all(np.array_equal(v, other._columns[k]) for k, v in self._columns.items()))

    @property
    def names(self) -> tuple:
        return tuple(self._columns)

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1])

    def at(self, time_s: float) -> dict:
        """Every column at ``time_s`` (linear between points, held beyond the ends)."""
        return {name: float(np.interp(time_s, self.time_s, value)) for name, value in self._columns.items()}

    # --- the model's vectors ---------------------------------------------------------------------------------
    def states(self) -> np.ndarray:
        """(7, n): w, u ft/s, theta rad, q rad/s, Omega rad/s, h, x ft."""
        return np.array([_to_model(name, self._columns[name]) for name in STATE_COLUMNS])

    def controls(self) -> np.ndarray:
        """(3, n): thrust lb, stick in, nacelle rad."""
        return np.array([_to_model(name, self._columns[name]) for name in CONTROL_COLUMNS])

    def power_fractions(self) -> np.ndarray:
        """(n,): the share of P_a the engines deliver, 1 where the trajectory has no power_fraction column (one
        recorded before the column existed: the engines then always delivered P_a)."""
        return self._columns.get("power_fraction", np.ones(len(self.time_s)))

    def state_at(self, time_s: float) -> np.ndarray:
        return np.array([_to_model(name, np.interp(time_s, self.time_s, self._columns[name]))
                         for name in STATE_COLUMNS])

    def control_at(self, time_s: float) -> np.ndarray:
        return np.array([_to_model(name, np.interp(time_s, self.time_s, self._columns[name]))
                         for name in CONTROL_COLUMNS])

    @classmethod
    def from_model(cls, time_s, states, controls, **columns) -> "Trajectory":
        """From the model's state (7, n) and control (3, n) arrays (rad), with any further columns by name."""
        values = {name: _from_model(name, row) for name, row in zip(STATE_COLUMNS, np.asarray(states))}
        values.update({name: _from_model(name, row) for name, row in zip(CONTROL_COLUMNS, np.asarray(controls))})
        values.update(columns)
        return cls(time_s, values)

    @classmethod
    def from_points(cls, time_s, points) -> "Trajectory":
        """From point objects carrying columns as attributes (tiltrotor_msgs/TrajectoryPoint, as rclpy or rosbags
        reads it): every column the points have."""
        names = [name for name in COLUMN_NAMES if points and hasattr(points[0], name)]
        return cls(time_s, {name: [getattr(point, name) for point in points] for name in names})

    # --- JSON -------------------------------------------------------------------------------------------------
    def to_json(self, names=None) -> dict:
        """{"time_s": [...], name: [...], alias: [...]} for ``names`` (default: every column)."""
        data = {"time_s": self.time_s.tolist()}
        for column in COLUMNS:
            if column.name in self._columns and (names is None or column.name in names):
                data[column.name] = self._columns[column.name].tolist()
                if column.json_alias:
                    data[column.json_alias] = data[column.name]
        return data

    @classmethod
    def from_json(cls, data: dict) -> "Trajectory":
        """From to_json()'s dict (a column under its name or its alias, not both with different values)."""
        if not isinstance(data, dict) or "time_s" not in data:
            raise TrajectoryError(f"a trajectory needs time_s and its columns, got "
                                  f"{type(data).__name__ if not isinstance(data, dict) else sorted(data)}")
        columns = {}
        for key, value in data.items():
            if key == "time_s":
                continue
            name = _BY_ALIAS.get(key, key)
            if name in columns and key in _BY_ALIAS:
                if not np.array_equal(np.asarray(value, dtype=float), columns[name]):
                    raise TrajectoryError(f"trajectory {key} and {name} differ: give one of them")
                continue
            columns[name] = np.asarray(value, dtype=float)
        return cls(data["time_s"], columns)


def columns_from_model(state, control) -> dict:
    """{column: value} of one model state and control vector (rad to deg where the column is in deg)."""
    return {**{name: float(_from_model(name, v)) for name, v in zip(STATE_COLUMNS, state)},
            **{name: float(_from_model(name, v)) for name, v in zip(CONTROL_COLUMNS, control)}}


def model_from_columns(values: dict) -> tuple[np.ndarray, np.ndarray]:
    """(state, control) model vectors from values by column name (the inverse of columns_from_model)."""
    return (np.array([_to_model(name, values[name]) for name in STATE_COLUMNS], dtype=float),
            np.array([_to_model(name, values[name]) for name in CONTROL_COLUMNS], dtype=float))


def _to_model(name: str, value):
    return np.radians(value) if name in _ANGLES else np.asarray(value, dtype=float)


def _from_model(name: str, value):
    return np.degrees(value) if name in _ANGLES else np.asarray(value, dtype=float)

