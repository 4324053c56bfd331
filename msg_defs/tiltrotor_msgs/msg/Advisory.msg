# The takeoff-decision advisory, published for every state message received (and at 20 Hz when
# states stop arriving, then with status STALE).

# what to do if an engine fails now (or, after a failure, what is being done)
uint8 ACTION_REJECT=0
uint8 ACTION_CONTINUE=1

# why that action (advisory/choice.py); "fits": possible, and its runway required within the runway available
uint8 REASON_PROCEDURE=0               # the procedure's action (by the TDP) fits
uint8 REASON_PROCEDURE_NOT_POSSIBLE=1  # the procedure's action is not possible from the actual state; the other fits
uint8 REASON_PROCEDURE_OVERRUNS=2      # the procedure's action needs more than the runway available; the other fits
uint8 REASON_NEITHER_FITS=3            # neither fits: of those possible, the one with the smaller overrun
uint8 REASON_NONE_POSSIBLE=4           # neither is possible from this state: the procedure's action
uint8 REASON_PROCEDURE_UNCERTAIN=5     # the procedure's action fits only by the plan's figure for another aircraft
                                       # than the one measured; the other fits by the actual aircraft's

# where a runway required came from
uint8 SOURCE_PLAN=0             # the precomputed plan indexed by the state (speed on the ground roll, height in the climb)
uint8 SOURCE_WHATIF=1           # the what-if planner: solved from a recent actual state, carried to this one
uint8 SOURCE_ANALYTIC=2         # exact without a solve: a rejection on the ground roll (delay, then braking)

# the aircraft against the plan (advisory/performance.py)
uint8 PERFORMANCE_UNKNOWN=0     # no confident estimate yet
uint8 PERFORMANCE_NOMINAL=1
uint8 PERFORMANCE_BELOW_PLAN=2  # heavier, slower or in thinner air than planned, past the thresholds
uint8 PERFORMANCE_ABOVE_PLAN=3

# input status
uint8 STATUS_OK=0
uint8 STATUS_STALE=1            # no state for longer than the stale timeout (0.2 s)
uint8 STATUS_INPUT_INVALID=2    # the last state was NaN, infinite or out of range: ignored
uint8 STATUS_INITIALISING=3     # the plan is still being computed (also while re-planning for new parameters)
uint8 STATUS_INPUT_REJECTED=4   # the last state failed authentication or its sequence (input_issue): ignored
uint8 STATUS_INACTIVE=5         # the advisor was deactivated (lifecycle): no advice until it is activated again
uint8 STATUS_INPUT_SUSPECT=6    # the state is usable but its source is not certain (input_issue): advice given

# plan status
uint8 PLAN_NONE=0               # no plan yet
uint8 PLAN_PRECOMPUTED=1        # the start-up decision analysis (no failure yet)
uint8 PLAN_REPLANNING=2         # failure detected, re-plan from the actual state running
uint8 PLAN_REPLANNED=3          # re-planned from the actual state, trajectory published
uint8 PLAN_FALLBACK=4           # the re-plan failed or took too long: the precomputed plan is flown
uint8 PLAN_RECONFIGURING=5      # parameters changed on the ground: the plan for them is being computed

# where the wind assumed came from (wind_source)
uint8 WIND_CONFIGURED=0         # the advisor's wind_kn parameter
uint8 WIND_ESTIMATED=1          # the estimate from airspeed against ground speed: off by > 2 kn + 3 standard errors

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

# the procedure's action and why the advised one (the same unless the procedure's does not fit)
uint8 procedural_action
uint8 reason
string reason_detail

# the runway required above: where each came from, and the what-if answer behind it
uint8 cto_source
uint8 rto_source
string cto_whatif_status        # optimal, infeasible, failed; "" before the first answer
string rto_whatif_status
float64 cto_whatif_state_time_s # time_s of the state the answer used was solved for (NaN: none used)
float64 rto_whatif_state_time_s
float64 cto_whatif_age_s        # state_time_s minus that (NaN: none used)
float64 rto_whatif_age_s

# performance monitoring, from the states before any failure
uint8 performance
bool performance_confident
float64 estimated_weight_lb           # effective weight (NaN: no estimate yet)
float64 estimated_weight_uncertainty_lb
float64 estimated_air_density         # effective, slug/ft^3
float64 measured_acceleration_g       # along the path
float64 acceleration_shortfall_g      # the procedure's minus the measured
bool whatif_uses_estimate             # the runways required (and a re-plan) assume the estimated aircraft
string performance_detail

# the wind along the runway (+ headwind, - tailwind) the runways required assume, and the estimate
float64 wind_assumed_kn
uint8 wind_source
float64 wind_estimated_kn       # median of the takeoff's states so far (NaN: none yet)
float64 wind_estimate_uncertainty_kn  # its standard error from one-second blocks (NaN: under 2 s of samples)

# what was wrong with the state answered (advisory/input_guard.py); INPUT_NONE with STATUS_OK
uint8 INPUT_NONE=0
uint8 INPUT_OUT_OF_RANGE=1      # a number NaN, infinite or outside its valid range
uint8 INPUT_BAD_ENUM=2          # phase or engine_status not one of the message's constants
uint8 INPUT_TIME_BACKWARDS=3    # time_s before that of the previous state
uint8 INPUT_DUPLICATE=4         # the same time_s (and sequence) as the previous state
uint8 INPUT_TIME_JUMP=5         # time_s more than the allowed step after the previous state
uint8 INPUT_TOO_FREQUENT=6      # time_s closer to the previous state's than the shortest allowed step
uint8 INPUT_BAD_MAC=7           # with a key: the mac does not verify (unsigned, other key, altered)
uint8 INPUT_REPLAYED=8          # with a key: a sequence number already seen
uint8 INPUT_OUT_OF_SEQUENCE=9   # with a key: a sequence number before the last one accepted
uint8 INPUT_MULTIPLE_PUBLISHERS=10  # without a key: more than one publisher on the state topic (status SUSPECT)
uint8 INPUT_UNDECODABLE=11      # bytes on the state topic that are no AircraftState (state_stamp zero): ignored

uint8 input_issue
uint64 state_sequence           # the sequence of the state answered
uint64 states_rejected          # states ignored since the advisor started (every input_issue but SUSPECT)
bool authenticated              # the advisor has a key: the state answered verified and this advisory is signed
float64 weight_lb               # the gross weight the plan and the advice are computed for
uint8 state_publishers          # publishers matched on the state topic

# message authentication, as in AircraftState
uint64 sequence
uint8[32] mac
