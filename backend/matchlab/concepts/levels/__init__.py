"""Concepts across levels and leagues: variables and hubs propagated from level N to level N+1
(thesis §4.9, Tables 4.15-4.17; :mod:`.multilevel`) and common to two leagues after team-size
scaling (§4.10, Tables 4.18-4.21; :mod:`.leagues`)."""
