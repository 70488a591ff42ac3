"""What the routes call: plain functions over a session and validated bodies."""
