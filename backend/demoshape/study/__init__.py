"""The study domain (paper §IV-B): protocol, counterbalancing, sessions, exports. No HTTP."""
