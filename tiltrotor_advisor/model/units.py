"""The units of the model (ft, lb, slug, s, rad, as MODEL.md) and the conversions at its edges.

Inside the model every quantity is in ft, lb, slug, s and rad; knots, degrees and horsepower appear only
where people read or give numbers (the CLI, messages, plots, the parameter set's hp and deg).
"""

GRAVITY_FT_S2 = 32.174  # standard gravity, 9.80665 m/s^2
HP_TO_FT_LB_S = 550.0  # MODEL.md: hp = 550 ft lb/s
KNOT_TO_FT_S = 1.6878098571  # 1852 m / 3600 s
FT_TO_M = 0.3048
