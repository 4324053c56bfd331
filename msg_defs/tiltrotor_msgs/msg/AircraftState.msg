# The aircraft state, published by the simulator (or the flight computer) at 50 Hz.
# Physical units as the model states them (MODEL.md section 2): ft, ft/s, deg, rad/s, lb, hp.

# takeoff phase
uint8 PHASE_GROUND_ROLL=0        # accelerating on the runway, all engines
uint8 PHASE_CLIMB=1              # nominal climb at the procedure's flight-path angle
uint8 PHASE_PILOT_DELAY=2        # engine failed, stick and nacelle frozen for the pilot delay
uint8 PHASE_CONTINUED_TAKEOFF=3  # flying the CTO reference
uint8 PHASE_REJECTED_TAKEOFF=4   # flying the RTO reference (airborne part)
uint8 PHASE_BRAKING=5            # on the runway, braking to a stop
uint8 PHASE_CLIMB_OUT=6          # takeoff complete: screen height and steady climb reached
uint8 PHASE_STOPPED=7            # stopped on the runway

# engine status, one entry per engine (left, right)
uint8 ENGINE_RUNNING=0
uint8 ENGINE_FAILED=1

std_msgs/Header header          # stamp: when the state was published; frame_id: "runway"
float64 time_s                  # simulated time since brake release

# the seven states of the model
float64 w_ft_s                  # body-axis velocity, down
float64 u_ft_s                  # body-axis velocity, forward
float64 pitch_deg               # theta
float64 pitch_rate_deg_s        # q
float64 rotor_speed_rad_s       # Omega
float64 height_ft               # h, wheels above the runway
float64 distance_ft             # x, from brake release

float64 airspeed_kn
float64 flight_path_angle_deg

# the three controls
float64 thrust_lb               # total of both rotors
float64 stick_in                # longitudinal stick, + forward
float64 nacelle_deg             # 90 = helicopter mode

float64 power_available_hp      # total of both engines, after transmission losses
float64 power_required_hp

uint8[2] engine_status
uint8 phase

# the wind along the runway: airspeed_kn is through the air, the seven states' velocity over the ground
float64 ground_speed_kn         # x' of eq. (7), along the runway
float64 wind_kn                 # headwind at the aircraft (+ headwind, - tailwind) as the source knows it; NaN: unknown

# message authentication (docs/security.md): sequence rises by one per message of this publisher; with a key,
# mac = HMAC-SHA256(key, CDR bytes of this message with mac set to 32 zero bytes); without one, all zero
uint64 sequence
uint8[32] mac
