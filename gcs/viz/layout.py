"""The recording's layout (``blueprint.py``) as the viewer gets it: made active once.

rerun 0.41 keeps what the operator changes in a view (the map or the 3D scene's camera moved or
zoomed, a tab chosen, the events scrolled) in the *active* blueprint, and a blueprint sent with
``make_active`` replaces it whole: every re-send reset the cameras. So the layout becomes active
once per recording, when it opens (``viewer.open_recording`` sends it as the default blueprint,
which a viewer without one for this application takes as its active one). A Cobot heard later
gets its panels in a new *default* blueprint only (``make_active=False, make_default=True``): the
view in use stays as the operator left it, rerun's "Reset to default blueprint" brings the new
panels in, and an INFO event says so. A recording that ends with such a layout makes it active
once more as it closes, so its ``.rrd`` opens with every Cobot's panels.
"""

from __future__ import annotations

from collections.abc import Iterable

import rerun as rr

from gcs.fleet.events import Event, Kind, Level
from gcs.fleet.fleet import Fleet

from .blueprint import build_blueprint


class RecordingLayout:
    """The Cobots the layout shows and whether the active one lags behind (module doc)."""

    def __init__(self, rec: rr.RecordingStream, fleet: Fleet, cobots: Iterable[int]) -> None:
        self.rec = rec
        self.fleet = fleet
        self.cobots = set(cobots)
        self.defaults_sent = 0  # layouts sent as the default only (a Cobot heard later)
        self._behind = False  # the active layout lacks a Cobot the default has

    def add_cobot(self, sysid: int) -> None:
        """A Cobot first heard: a new default layout with its panels, if it had none."""
        if sysid in self.cobots:
            return
        self.cobots.add(sysid)
        self.rec.send_blueprint(build_blueprint(self.cobots), make_active=False, make_default=True)
        self.defaults_sent += 1
        self._behind = True
        text = (
            "its panels are in the viewer's default layout (rerun: 'Reset to default blueprint' "
            "shows them; the layout in use is kept as it is; gcs --cobots lays them out at start)"
        )
        f = self.fleet
        f.events.append(Event(f.t_vehicle_s, f.t_wall_s, sysid, Kind.LINK, Level.INFO, text))

    def finish(self) -> None:
        """The recording ends: a layout that grew becomes the active one (for the ``.rrd``)."""
        if self._behind:
            self.rec.send_blueprint(build_blueprint(self.cobots), make_active=True, make_default=True)
            self._behind = False
