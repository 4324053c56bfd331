"""tiltrotor_advisor: takeoff-decision advisory for the Bell XV-15 after one engine failure."""

__version__ = "0.1.0"
