# The simulator node's parameters, at their defaults (README "Parameters"); read at start.
#   simulator_node --ros-args --params-file config/simulator.yaml [-p name:=value ...]
# Installed with the package as share/tiltrotor_advisor/config/simulator.yaml.
tiltrotor_simulator:
  ros__parameters:
    # the aircraft flown, the model and the procedure
    weight_lb: 14000.0              # gross weight (lb), 10,000-16,000
    governor: "off"                 # rotor governor after the pilot delay: off or on
    braking_g: 0.2                  # braking deceleration on the runway (g)
    wind_kn: 0.0                    # steady wind along the runway (kn): + headwind, - tailwind
    model_parameters: [""]          # NAME=VALUE of `tiltrotor params`
    liftoff_speed_kn: 40.0
    climb_angle_deg: 8.0
    acceleration_g: 0.2
    # the engine failure: at most one trigger (negative: not by it)
    failure_time_s: -1.0            # s after brake release
    failure_height_ft: -1.0         # climb height (ft, 0 = at lift-off)
    failure_distance_ft: -1.0       # from brake release (ft)
    failed_engine: 1                # 0 left, 1 right
    # the air (MIL-HDBK-1797)
    gust_kn: 0.0                    # peak of a 1-cosine gust (kn, + headwind)
    gust_start_s: 0.0
    gust_ramp_s: 1.0
    turbulence_w20_kn: 0.0          # Dryden turbulence: the wind at 20 ft (kn)
    wind_seed: 0
    # running
    rate_hz: 50.0                   # state rate in simulated time (Hz)
    real_time_factor: 1.0           # simulated seconds per wall-clock second
    wait_for_plan_s: 120.0          # wait this long for the advisor's references before brake release
    wait_for_subscribers: 1         # and for this many subscribers of the state topic
    hold_after_done_s: 0.5
    exit_when_done: true
    lockstep: false                 # simulated time: publish /clock, wait for the advisory of each state
    lockstep_wait_s: 30.0           # lockstep: the longest (wall clock) to wait for an advisory
    auth_key_file: ""               # the key the advisor has: sign states, verify advisories and references
    state_topic: "/tiltrotor/state"
    advisory_topic: "/tiltrotor/advisory"
    reference_prefix: "/tiltrotor/reference"
