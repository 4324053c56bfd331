# An optimal continued (CTO) or rejected (RTO) takeoff trajectory after one engine failure.
# Published latched (TRANSIENT_LOCAL) whenever it changes.

uint8 KIND_CTO=0
uint8 KIND_RTO=1

# where the trajectory came from
uint8 SOURCE_PRECOMPUTED=0      # start-up decision analysis, for a failure at the nearest analysed point
uint8 SOURCE_REPLANNED=1        # solved from the actual state after the failure
uint8 SOURCE_FALLBACK=2         # the precomputed one, flown because the re-plan failed or was late

std_msgs/Header header
uint8 kind
uint8 source
bool active                     # true: the trajectory to fly now (an engine has failed)
string solver_status            # optimal, infeasible, failed (never an unconverged answer without saying so)
float64 runway_required_ft

float64 failure_distance_ft     # the failure this trajectory is for
float64 failure_height_ft
float64 failure_speed_kn
float64 start_time_s            # simulated time (since brake release) of time_from_start = 0: the end of the pilot delay

TrajectoryPoint[] points

# message authentication (docs/security.md): sequence rises by one per message of this publisher; with a key,
# mac = HMAC-SHA256(key, CDR bytes of this message with mac set to 32 zero bytes); without one, all zero
uint64 sequence
uint8[32] mac
