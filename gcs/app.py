"""Assemble a ground station from options: link, tlog, recording sinks, viewer, session.

This is the programmatic entry point (the CLI and the demo both use it)::

    from gcs.app import GcsOptions, open_gcs
    from companion.airframe import load_airframe

    with open_gcs(load_airframe("titan"), GcsOptions(connect="udpin:127.0.0.1:14550",
                                                   save_rrd=Path("run.rrd"), tlog=Path("run.tlog"))) as gcs:
        gcs.wait_for_cobots((1, 2))
        print(gcs.command("arm", 1))           # CommandResult: the ack or the refusal and its reason
        gcs.wait_until(lambda f: f.cobot(1).armed, timeout_s=5)

Closing the session (the ``with`` block) stops the I/O thread, flushes and closes the tlog and the
``.rrd``, and stops a viewer process that it started.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from companion.airframe import Airframe
from gcs.fleet.fleet import Fleet
from gcs.fleet.tracks import GeoOrigin
from gcs.link.decode import DecodeCounters, FrameDecoder
from gcs.link.signing import gcs_signing
from gcs.link.udp import open_link
from gcs.recording.tlog import TlogWriter
from gcs.session.session import GCS_SYSID, GcsSession
from gcs.viz.viewer import ViewerProcess, open_recording, serve_web, spawn_native

from .viz.batching import Batching, batching_for
from .viz.blueprint import build_blueprint
from .viz.geometry import HeightFn, flat_terrain
from .viz.layout import RecordingLayout
from .viz.recorder import TelemetryRecorder

VIEWERS = ("none", "spawn", "web")
APPLICATION_ID = "shapeshifter_gcs"


@dataclass(frozen=True, slots=True)
class GcsOptions:
    """How to run the GCS. ``viewer``: "none" (headless), "spawn" (native viewer), "web"
    (rerun's web viewer on 127.0.0.1; ``web_port``/``grpc_port`` 0 picks free ports)."""

    connect: str = "udpin:0.0.0.0:14550"
    save_rrd: Path | None = None
    tlog: Path | None = None
    viewer: str = "none"
    web_port: int = 0
    grpc_port: int = 0
    terrain: str = "flat"
    slope_deg: float = 5.0
    terrain_half_extent_m: float = 150.0
    cobots: tuple[int, ...] = (1, 2)
    gcs_sysid: int = GCS_SYSID
    application_id: str = APPLICATION_ID
    recording_id: str | None = None
    signing_key: bytes | None = None  # MAVLink 2 signing of the link (gcs.link.signing.load_key)
    signing_state: Path | None = None  # where its timestamps persist (None: in memory only)
    accept_unsigned: bool = False  # with a key: take unsigned frames too (counted)
    batching: Batching | None = None  # None: chosen from the sinks (gcs.viz.batching.batching_for)


def terrain_height_fn(name: str, slope_deg: float = 5.0) -> HeightFn:
    """The SITL's own terrain (``sitl_models.terrain``), so the scene draws the ground it simulates."""
    if name == "flat":
        return flat_terrain
    from sitl_models.api import terrain_by_name

    return terrain_by_name(name, slope_deg).height_m


def geo_origin(cfg: Airframe) -> GeoOrigin:
    w = cfg.world
    return GeoOrigin(w.origin_lat_deg, w.origin_lon_deg, w.origin_alt_m, w.body_radius_m)


def new_recorder(
    cfg: Airframe,
    options: GcsOptions,
    viewer: ViewerProcess | None = None,
    fleet: Fleet | None = None,
    counters: DecodeCounters | None = None,
) -> TelemetryRecorder:
    """The rerun recording (sinks from ``options``) with its static scene, and its recorder of
    ``fleet`` (a session's; a new one for replay)."""
    blueprint = build_blueprint(options.cobots)
    batching = options.batching or batching_for(options.save_rrd, viewer is not None)
    rec = open_recording(
        options.application_id,
        blueprint,
        save=options.save_rrd,
        viewer=viewer,
        recording_id=options.recording_id,
        batcher_config=batching.batcher_config(),
    )
    if fleet is None:
        fleet = Fleet(options.gcs_sysid, geo_origin(cfg))
    recorder = TelemetryRecorder(
        rec,
        cfg,
        fleet,
        counters=counters,
        terrain=terrain_height_fn(options.terrain, options.slope_deg),
        terrain_half_extent_m=options.terrain_half_extent_m,
        batching=batching,
        save_path=options.save_rrd,
    )
    layout = RecordingLayout(rec, fleet, options.cobots)  # active once (viz/layout.py)
    recorder.on_new_cobot.append(layout.add_cobot)
    recorder.on_close.append(layout.finish)
    recorder.log_static()
    return recorder


def open_gcs(cfg: Airframe, options: GcsOptions) -> GcsSession:
    """A started ``GcsSession``; close it (or use ``with``) to stop everything it opened."""
    if options.viewer not in VIEWERS:
        raise ValueError(f"viewer {options.viewer!r}: choose one of {', '.join(VIEWERS)}")
    viewer: ViewerProcess | None = None
    if options.viewer == "web":
        viewer = serve_web(options.grpc_port, options.web_port)
    elif options.viewer == "spawn":
        viewer = spawn_native(options.grpc_port)
    signing = None
    try:
        if options.signing_key is not None:
            signing = gcs_signing(
                options.signing_key, options.signing_state, accept_unsigned=options.accept_unsigned
            )
        link = open_link(options.connect)
    except Exception:
        if signing is not None:
            signing.state.close()
        if viewer is not None:
            viewer.stop()
        raise
    decoder = FrameDecoder(signing)
    tlog = TlogWriter(options.tlog) if options.tlog is not None else None

    def recorder(fleet: Fleet, counters: DecodeCounters) -> TelemetryRecorder:
        return new_recorder(cfg, options, viewer, fleet, counters)

    session = GcsSession(
        link,
        recorder,
        origin=geo_origin(cfg),
        tlog=tlog,
        decoder=decoder,
        gcs_sysid=options.gcs_sysid,
        signing=signing,
    )
    session.viewer = viewer
    return session.start()
