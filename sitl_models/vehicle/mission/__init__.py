"""Missions the PX4 way: the transfer protocol (``protocol``), the stored plans (``store``), the
navigator that flies AUTO.MISSION (``navigator``), the geofence (``geofence``) and the orbit
(``orbit``). Pure: no socket, no clock; every call carries the vehicle time."""
