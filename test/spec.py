"""What the tests expect, from the specification: ../shared/spec/MODEL.md (the paper's equations and its
Appendix B), STUDIES.md and the units' definitions.  Written here, never imported from the code under test,
so that a change of a constant in the package cannot move the expectation with it.
"""

# units
GRAVITY_FT_S2 = 32.174  # standard gravity, 9.80665 m/s^2
KNOT_FT_S = 1.6878098571  # 1852 m / 3600 s in ft/s
HP_FT_LB_S = 550.0  # MODEL.md: hp = 550 ft lb/s

# MODEL.md section 12 (the paper's Appendix B) and STUDIES.md nominal
NOMINAL_WEIGHT_LB = 14000.0  # STUDIES.md nominal
ROTOR_RADIUS_FT = 12.5
ROTOR_SPEED_RAD_S = 61.68  # Omega0
SOLIDITY = 0.089
NACELLE_RANGE_DEG = (0.0, 95.0)
PITCH_RANGE_DEG = (-40.0, 40.0)  # (31)
CT_OVER_SIGMA_RANGE = (0.0001, 0.17)  # (32)
STICK_MAX_IN = 5.0  # XV15_DATA.md estimate; only s / s_max enters the model
P_OEI_HP = 1250.0
POWER_DECAY_S = 0.2  # t_p
PILOT_DELAY_S = 1.0  # t_d
GOVERNOR_GAIN_PER_S = 12.0  # K_Omega
NACELLE_RATE_DEG_S = 7.5  # (33)
THRUST_RATE_LIMIT = 5.0  # |dCTbar/dtau|, (33)
STICK_RATE_LIMIT = 0.5  # |dsbar/dtau|, (33)
AIR_DENSITY_SLUG_FT3 = 0.0023769
BLADE_CD = 0.015  # App. B's constant c_d; the model's profile drag now follows TM-86833 (issue 17)
K_IND = 1.10  # MODEL.md section 12 since issue 17 (App. B's list says 1.15)
ETA_P = 0.95
FLAP_DEG = 20.0

# MODEL.md section 6: the nominal short takeoff
LIFTOFF_SPEED_KN = 40.0
CLIMB_ANGLE_DEG = 8.0
ACCELERATION_G = 0.2
PROCEDURE_NACELLE_DEG = 70.0
FAILURE_HEIGHT_FT = 10.0

# MODEL.md sections 8-10: the continued and rejected takeoff
CTO_HEIGHT_FT = 35.0  # (35)
CTO_CLIMB_RATE_FPM = 100.0  # (36)
BRAKING_G = 0.2  # a_b of (42)
RTO_TOUCHDOWN_SPEED_FT_S = 100.0  # (44)
RTO_SINK_RATE_FT_S = 10.0  # (45)
RTO_PITCH_RANGE_DEG = (-5.0, 10.0)  # (46)
RTO_NACELLE_MIN_DEG = 60.0  # (47)
GOVERNOR_OFF_ROTOR_SPEED_RATIO = (0.78, 1.10)  # section 10
GOVERNOR_ON_ROTOR_SPEED_RATIO = (0.998, 1.002)
ROTOR_SPEED_RATIO = {"off": GOVERNOR_OFF_ROTOR_SPEED_RATIO, "on": GOVERNOR_ON_ROTOR_SPEED_RATIO}

# STUDIES.md: design gross weight 13,000 lb, maximum 15,000; the weight range the tools accept
WEIGHT_RANGE_LB = (10000.0, 16000.0)
