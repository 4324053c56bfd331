"""Message authentication without ROS: the key file, HMAC-SHA256 and the sequence rule (docs/security.md)."""
