"""Thin ROS 2 adapters over the core: the simulator, advisor and recorder nodes.

Everything here imports rclpy; nothing in the core (the package one level up) does.
"""
