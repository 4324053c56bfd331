# The takeoff-decision advisory, published for every state message received (and at 20 Hz when
# states stop arriving, then with status STALE).

# what to do if an engine fails now (or, after a failure, what is being done)
uint8 ACTION_REJECT=0
uint8 ACTION_CONTINUE=1

# input status
uint8 STATUS_OK=0
uint8 STATUS_STALE=1            # no state for longer than the stale timeout (0.2 s)
uint8 STATUS_INPUT_INVALID=2    # the last state was NaN, infinite or out of range: ignored
uint8 STATUS_INITIALISING=3     # the plan is still being computed

# plan status
uint8 PLAN_NONE=0               # no plan yet
uint8 PLAN_PRECOMPUTED=1        # the start-up decision analysis (no failure yet)
uint8 PLAN_REPLANNING=2         # failure detected, re-plan from the actual state running
uint8 PLAN_REPLANNED=3          # re-planned from the actual state, trajectory published
uint8 PLAN_FALLBACK=4           # the re-plan failed or took too long: the precomputed plan is flown

std_msgs/Header header          # stamp: when the advisory was published
builtin_interfaces/Time state_stamp   # header.stamp of the state it answers
float64 state_time_s            # that state's time_s

uint8 status
string status_detail

bool past_tdp
uint8 action
bool engine_failed
bool takeoff_allowed            # the field length required fits the runway available

float64 runway_available_ft
float64 cto_runway_required_ft  # for a failure now (NaN if a CTO is not possible)
float64 rto_runway_required_ft  # for a failure now
float64 cto_margin_ft           # runway available - CTO runway required
float64 rto_margin_ft           # runway available - RTO runway required
float64 field_length_required_ft
float64 balanced_field_length_ft

float64 tdp_distance_ft
float64 tdp_height_ft
float64 tdp_speed_kn

uint8 plan_status
string plan_detail
float64 decision_time_ms        # time spent in the state callback to produce this advisory
