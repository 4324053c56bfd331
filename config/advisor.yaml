# The advisor node's parameters, at their defaults (docs/security.md, README "Parameters").
#   advisor_node --ros-args --params-file config/advisor.yaml [-p name:=value ...]
# Installed with the package as share/tiltrotor_advisor/config/advisor.yaml.  Parameters marked
# "runtime" may also be changed while the node runs (ros2 param set style, through the parameter
# services): on the ground before the takeoff roll the advisor re-plans in the background; once the
# roll has begun the change is refused with the reason.  The others are read at start.
tiltrotor_advisor:
  ros__parameters:
    # the aircraft, the model and the procedure (runtime)
    weight_lb: 14000.0              # gross weight (lb), 10,000-16,000
    governor: "off"                 # rotor governor after the pilot delay: off or on
    braking_g: 0.2                  # braking deceleration on the runway (g): 0.2 dry, 0.14 wet
    wind_kn: 0.0                    # steady wind along the runway (kn): + headwind, - tailwind
    model_parameters: [""]          # NAME=VALUE of `tiltrotor params`, e.g. ["k_ind=1.2"]
    liftoff_speed_kn: 40.0          # procedure lift-off speed V_L (kn)
    climb_angle_deg: 8.0            # procedure climb angle (deg)
    acceleration_g: 0.2             # procedure acceleration (g)
    # the runway and the session (runtime)
    runway_available_ft: 1000.0     # runway available (ft)
    stale_timeout_s: 0.2            # no state for this long: status STALE
    replan_timeout_s: 0.8           # a re-plan not back in this time: the precomputed plan is flown
    replan_max_iterations: 100      # IPOPT iteration cap of the re-plan
    whatif: true                    # keep solving the CTO and RTO from the latest state (two processes)
    whatif_max_iterations: 40       # IPOPT iteration cap of a what-if solve
    test_replan_delay_s: 0.0        # only for testing the too-late fallback
    wait_for_subscribers: 0         # before announcing the plan, wait for this many advisory subscribers
    # read at start
    auth_key_file: ""               # key of `tiltrotor keygen FILE` (mode 0600): sign and verify; "" unauthenticated
    autostart: true                 # configure and activate at start; false: wait for the lifecycle services
    min_state_step_s: 0.005         # states closer than this in time_s are not used (TOO_FREQUENT)
    max_state_step_s: 1.0           # a state this much later than the previous is refused (TIME_JUMP)
    lockstep: false                 # simulated time (with use_sim_time and the simulator's lockstep): answers at fixed latencies
    lockstep_cto_latency_s: 0.04    # lockstep: simulated time after its state when a CTO what-if answer is used
    lockstep_rto_latency_s: 0.1     # lockstep: the same for an RTO what-if answer
    lockstep_replan_latency_s: 0.1  # lockstep: simulated time after the failure when the re-plan is used
    lockstep_wait_s: 30.0           # lockstep: STALE only after this long (wall clock) without a state
    worker_hang_s: 5.0              # a process on a request that uses no CPU (and is not runnable) this long is restarted
    state_topic: "/tiltrotor/state"
    advisory_topic: "/tiltrotor/advisory"
    reference_prefix: "/tiltrotor/reference"
    diagnostics_topic: "/diagnostics"
