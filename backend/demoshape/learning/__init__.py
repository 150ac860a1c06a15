"""Behavioural cloning of the throwing policy from demonstrations (paper §IV-B.5, §V-B.2)."""
