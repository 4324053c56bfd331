# One point of a reference trajectory: the states and controls of the model at a time.
builtin_interfaces/Duration time_from_start

float64 w_ft_s
float64 u_ft_s
float64 pitch_deg
float64 pitch_rate_deg_s
float64 rotor_speed_rad_s
float64 height_ft
float64 distance_ft

float64 thrust_lb
float64 stick_in
float64 nacelle_deg

float64 airspeed_kn
float64 power_required_hp
float64 power_available_hp      # what the engines can deliver (eq. 18)
float64 power_fraction 1.0      # the share of it they are set to deliver: 1 but in a rejection that lowers the power
