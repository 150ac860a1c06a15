"""The station's robot: the thread that owns it, the desk that reaches it from every process."""
