"""Write a finished race to a Rerun recording (``.rrd``), columnar, with its blueprint.

All of racelab's Rerun calls live here (rerun-sdk is pinned: its API churns between releases).
:func:`write_rrd` takes a :class:`racelab.sim.race.RaceResult` and writes, in one go at the end
(``send_columns``; per-row logging is ~40x slower):

Timelines
    ``sim_time`` (duration, seconds, the log's ``t``) and ``step`` (sequence 0..n-1). Every
    time-varying column has one row per logged sample, ``len(log.t)`` (the initial state plus
    one per simulation step); the track has one 2-point segment per step (``len(log.t) - 1``
    rows, at ``t[1:]``).

Entities (``{b}`` is the boat's name)
    ``race/boats/{b}/yacht``            Transform3D columns: the boat's pose (see *Frames*)
    ``race/boats/{b}/yacht/hull|keel|mast``  static geometry in the boat frame
    ``race/boats/{b}/yacht/main|jib``   Transform3D columns (sheeting) + static sail mesh
    ``race/boats/{b}/yacht/rudder``     Transform3D columns (rudder angle) + static blade
    ``race/boats/{b}/track``            LineStrips3D columns, one segment per step
    ``race/boats/{b}/wind``             true wind at the boat: static arrow + Transform3D columns
    ``race/boats/{b}/crew/{who}``       StateChange lanes (helmsman / navigator / tailer)
    ``race/plots/{quantity}/{b}``       Scalars: speed, vmg, heel, rudder, awa, tws, twd, reef, flat
    ``race/log/{b}``                    TextLog: every crew/race event (``race/log/race`` for fleet ones)
    ``race/course/...``                 static marks, start/finish lines, bounds, mean wind field
    ``race/meta``                       static TextDocument: scenario, seed, results, ``complete``

Frames
    World: x east, y north, z up (``RIGHT_HAND_Z_UP``), metres. Boat frame: origin at mid-LOA on
    the waterline, x forward (bow), y to port, z up. The pose quaternion is
    ``q = Rz(pi/2 - psi) * Rx(phi)``: heading psi (clockwise from north) becomes a yaw about z,
    counter-clockwise from east, and heel phi (+ starboard down) a roll about the boat's x axis
    (a positive roll tips the masthead to starboard).

Sails and rudder
    Sheeting angle (boom / headsail clew) ``beta = -clip(awa / 2, -80 deg, 80 deg)``, a rotation
    about the boat's z axis at the mast (main) or the tack (headsail): the sail lies half the
    apparent wind angle off the centreline, to leeward (awa > 0 = wind from starboard puts the
    boom to port). The rudder blade turns by ``+delta`` about z at the stern (delta > 0 yaws the
    bow to starboard, so the trailing edge swings to starboard).

Plot quantities
    speed = u [kn]; vmg = velocity over ground towards the true wind at the boat,
    ``(xdot sin twd + ydot cos twd)`` [kn] (+ upwind, - downwind); heel = phi [deg]; rudder =
    delta [deg]; awa [deg] in (-180, 180]; tws [kn]; twd [deg] in [0, 360); reef, flat, twist [-];
    sheet = the sheeting angle beta [deg]; speed/{b}/target = the polar target speed [kn];
    awa/{b}/setpoint = the helmsman's awa_ref [deg].

The file is written to a temporary name in the destination directory and moved into place with
:func:`os.replace` once complete, so a failure mid-write leaves nothing at ``path``.
"""

from __future__ import annotations

import colorsys
import json
import math
import os
import zlib
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from racelab.physics.dynamics import S

__all__ = ["write_rrd", "blueprint", "save_blueprint", "boat_color", "KNOT", "PLOTS", "CAMERAS", "FIXED_CAMERAS", "camera_path",
           "entity_paths"]

KNOT = 0.514444  #: m/s per knot
APP_ID = "racelab"
SHEET_LIMIT = math.radians(80.0)

#: quantity -> (panel title, unit)
PLOTS = {
    "speed": ("Speed", "kn"),
    "vmg": ("VMG to windward", "kn"),
    "heel": ("Heel", "deg"),
    "rudder": ("Rudder", "deg"),
    "awa": ("AWA", "deg"),
    "tws": ("TWS", "kn"),
    "twd": ("TWD", "deg"),
    "reef": ("Reef", "-"),
    "flat": ("Flat", "-"),
    "twist": ("Twist", "-"),
    "sheet": ("Sheeting angle", "deg"),
}

_LEVELS = {"race": "WARN", "human": "WARN", "navigator": "INFO", "shadow": "INFO", "helmsman": "DEBUG",
           "tailer": "TRACE"}


def boat_color(boat_id: str) -> tuple[int, int, int, int]:
    """A stable RGBA colour for a boat, from a hash of its entity path (not its fleet index)."""
    h = zlib.crc32(f"race/boats/{boat_id}".encode()) / 2**32
    r, g, b = colorsys.hsv_to_rgb(h, 0.75, 0.95)
    return int(r * 255), int(g * 255), int(b * 255), 255


def entity_paths(boat_id: str) -> dict[str, str]:
    """Entity paths of one boat (for tests and blueprints)."""
    base = f"race/boats/{boat_id}"
    out = {"pose": f"{base}/yacht", "track": f"{base}/track", "wind": f"{base}/wind",
           "main": f"{base}/yacht/main", "jib": f"{base}/yacht/jib", "rudder": f"{base}/yacht/rudder",
           "log": f"race/log/{boat_id}"}
    out.update({f"plot:{q}": f"race/plots/{q}/{boat_id}" for q in PLOTS})
    return out


# ---------------------------------------------------------------------------------------- geometry

def _quat_z(a):
    """Quaternions (x, y, z, w) of rotations by a [rad] about z."""
    a = np.asarray(a, float)
    z = np.zeros_like(a)
    return np.stack([z, z, np.sin(a / 2), np.cos(a / 2)], -1)


def _pose_quat(psi, phi):
    """q = Rz(pi/2 - psi) * Rx(phi), as (x, y, z, w)."""
    yaw = np.pi / 2 - np.asarray(psi, float)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    cr, sr = np.cos(np.asarray(phi, float) / 2), np.sin(np.asarray(phi, float) / 2)
    # (0, 0, sy, cy) * (sr, 0, 0, cr)
    return np.stack([cy * sr, sy * sr, sy * cr, cy * cr], -1)


def _geometry(yacht):
    """Static boat-frame geometry of one yacht: dict of name -> values and pivots."""
    loa, boa = yacht.hull.length_overall, yacht.hull.beam_overall
    fb = float(getattr(yacht.hull, "freeboard", 1.0) or 1.0)
    mh = float(yacht.rig.mast_height)
    try:
        draft = float(yacht.draft)
    except Exception:  # noqa: BLE001 - drawing only
        draft = 0.12 * loa
    half = loa / 2
    # deck / waterline outline: pointed bow, transom stern
    xs = np.array([half, 0.25 * loa, -0.1 * loa, -half, -half, -0.1 * loa, 0.25 * loa, half])
    ys = np.array([0.0, boa / 2, boa / 2, 0.4 * boa, -0.4 * boa, -boa / 2, -boa / 2, 0.0])
    deck = np.stack([xs, ys, np.full_like(xs, fb)], 1)
    wl = np.stack([0.92 * xs, 0.85 * ys, np.zeros_like(xs)], 1)
    verticals = [np.array([deck[i], wl[i]]) for i in (0, 3, 4)]
    deck_tris = np.array([[0, i, i + 1] for i in range(1, len(xs) - 2)], dtype=np.uint32)
    x_mast = 0.12 * loa
    boom_z = fb + 0.08 * mh
    sails = {s.kind: s for s in yacht.rig.sails}
    main = sails.get("main")
    a_main = float(main.area) if main is not None else 0.35 * mh * mh * 0.3
    luff = mh - boom_z
    foot = min(2 * a_main / luff, 0.45 * loa)
    head = next((s for s in yacht.rig.sails if s.kind in ("jib", "code0")), None)
    a_jib = float(head.area) if head is not None else 0.6 * a_main
    bow = np.array([half * 0.95, 0.0, fb])
    jib_head_z = 0.9 * mh
    jib_foot = min(2 * a_jib / (jib_head_z - fb), bow[0] - x_mast + 0.45 * loa)
    chord_k = float(getattr(yacht.keel, "root_chord", 0.12 * loa))
    rud = yacht.rudder
    r_span = float(getattr(rud, "span", 0.4 * draft))
    r_chord = float(getattr(rud, "root_chord", 0.05 * loa))
    return {
        "deck": deck, "wl": wl, "verticals": verticals, "deck_tris": deck_tris,
        "keel_center": (0.0, 0.0, -draft / 2), "keel_half": (chord_k / 2, 0.12, draft / 2),
        "mast": np.array([[x_mast, 0.0, fb], [x_mast, 0.0, mh]]),
        # sails in their pivot frames (pivot at origin, sail aft along -x)
        "main_pivot": (x_mast, 0.0, 0.0),
        "main": np.array([[0.0, 0.0, boom_z], [0.0, 0.0, mh * 0.98], [-foot, 0.0, boom_z]]),
        "jib_pivot": (float(bow[0]), 0.0, 0.0),
        "jib": np.array([[0.0, 0.0, fb + 0.3], [x_mast - bow[0], 0.0, jib_head_z],
                         [-jib_foot, 0.0, fb + 0.3]]),
        "rudder_pivot": (-0.42 * loa, 0.0, 0.0),
        "rudder_center": (-r_chord / 2, 0.0, -r_span / 2),
        "rudder_half": (r_chord / 2, 0.06, r_span / 2),
        "loa": loa, "mh": mh,
    }


def _shade(c, k):
    return tuple(int(min(255, v * k)) for v in c[:3]) + (255,)


def _log_yacht_statics(rec, base, yacht, color):
    g = _geometry(yacht)
    rec.log(f"{base}/hull", rr.LineStrips3D([g["deck"], g["wl"], *g["verticals"]], colors=[color],
                                            radii=[0.05]), static=True)
    rec.log(f"{base}/hull/deck", rr.Mesh3D(vertex_positions=g["deck"], triangle_indices=g["deck_tris"],
                                           albedo_factor=_shade(color, 0.8)), static=True)
    rec.log(f"{base}/keel", rr.Boxes3D(centers=[g["keel_center"]], half_sizes=[g["keel_half"]],
                                       colors=[(60, 60, 60, 255)], fill_mode="solid"), static=True)
    rec.log(f"{base}/mast", rr.LineStrips3D([g["mast"]], colors=[(200, 200, 200, 255)], radii=[0.12]),
            static=True)
    for sail in ("main", "jib"):
        tri = g[sail]
        rec.log(f"{base}/{sail}/sail", rr.Mesh3D(vertex_positions=tri, triangle_indices=[[0, 1, 2]],
                                                  albedo_factor=(240, 240, 235, 230)), static=True)
        rec.log(f"{base}/{sail}/outline", rr.LineStrips3D([np.vstack([tri, tri[:1]])], colors=[color],
                                                           radii=[0.04]), static=True)
    rec.log(f"{base}/rudder/blade", rr.Boxes3D(centers=[g["rudder_center"]], half_sizes=[g["rudder_half"]],
                                               colors=[(60, 60, 60, 255)], fill_mode="solid"), static=True)
    return g


# ------------------------------------------------------------------------------------------ course

def _course_statics(rec, course, *, tws_mean, twd_mean, beat_angle=None):
    """Marks, lines, bounds, laylines, mean-wind arrows; returns the course's bounding box (x0, y0, x1, y1).

    Laylines are drawn for the mean wind: from each upwind target (mark or finish-line centre) back
    along the two close-hauled headings ``twd -/+ beat_angle`` (racelab.course.layline_headings), as
    long as the leg.
    """
    pts = []
    marks = []
    if hasattr(course.start, "x") and not hasattr(course.start, "x1"):
        marks.append(course.start)
    marks.extend(getattr(course, "marks", ()) or ())
    if marks:
        rec.log("race/course/marks", rr.Points3D([(m.x, m.y, 0.0) for m in marks], labels=[m.name for m in marks],
                                                 colors=[(255, 140, 0, 255)], radii=[2.0]), static=True)
        pts += [(m.x, m.y) for m in marks]
    for name, line in (("start", course.start), ("finish", getattr(course, "finish", None))):
        if line is None or not hasattr(line, "x1"):
            continue
        rec.log(f"race/course/{name}", rr.LineStrips3D([[(line.x1, line.y1, 0.0), (line.x2, line.y2, 0.0)]],
                                                       labels=[name], colors=[(255, 255, 0, 255)], radii=[0.5]),
                static=True)
        pts += [(line.x1, line.y1), (line.x2, line.y2)]
    bounds = []
    for leg in course.legs:
        b = leg.bound if leg.bound is not None else getattr(course, "bound", None)
        pts.append((leg.x1, leg.y1))            # the leg's target point (mark or finish-line centre)
        if not b:
            continue
        dx, dy = leg.x1 - leg.x0, leg.y1 - leg.y0
        n = math.hypot(dx, dy) or 1.0
        nx, ny = -dy / n * b, dx / n * b
        for s in (1, -1):
            bounds.append([(leg.x0 + s * nx, leg.y0 + s * ny, 0.0), (leg.x1 + s * nx, leg.y1 + s * ny, 0.0)])
    if beat_angle is not None and math.isfinite(beat_angle):
        from racelab.course import layline_headings, leg_type

        lay = []
        for leg in course.legs:
            if int(leg_type(twd_mean, leg.bearing, 2.0 * beat_angle)) != 1:   # upwind legs only
                continue
            for h in layline_headings(twd_mean, beat_angle):
                lay.append([(leg.x1, leg.y1, 0.0),
                            (leg.x1 - leg.length * math.sin(h), leg.y1 - leg.length * math.cos(h), 0.0)])
        if lay:
            rec.log("race/course/laylines", rr.LineStrips3D(lay, colors=[(200, 200, 255, 140)], radii=[0.6]),
                    static=True)
    if bounds:
        rec.log("race/course/bounds", rr.LineStrips3D(bounds, colors=[(255, 80, 80, 160)], radii=[1.0]),
                static=True)
    pts = np.array(pts if pts else [(0.0, 0.0)], float)
    x0, y0 = pts.min(0)
    x1, y1 = pts.max(0)
    # mean wind field: a 5x5 grid of arrows (pointing downwind), length 10 m per knot
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    span = max(x1 - x0, y1 - y0, 200.0)
    gx, gy = np.meshgrid(np.linspace(cx - span / 3, cx + span / 3, 5), np.linspace(cy - span / 3, cy + span / 3, 5))
    L = 10.0 * tws_mean / KNOT
    vec = (-L * math.sin(twd_mean), -L * math.cos(twd_mean), 0.0)
    origins = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], 1)
    rec.log("race/course/wind", rr.Arrows3D(origins=origins - np.array(vec) / 2, vectors=[vec] * len(origins),
                                            colors=[(120, 170, 255, 200)], radii=[1.2]), static=True)
    rec.log("race/course/wind/label", rr.Points3D([(x0 - span * 0.1, y1 + span * 0.1, 0.0)], radii=[0.1],
                                                  labels=[f"mean wind {tws_mean / KNOT:.1f} kn from "
                                                          f"{math.degrees(twd_mean) % 360:.0f} deg"]), static=True)
    return float(x0), float(y0), float(x1), float(y1)


# ---------------------------------------------------------------------------------------- cameras

#: The viewpoints (the paper offered nine cameras, section 7; five proved enough, section 5.2c).
#: name -> (parent, title, position in the parent frame [m, in units of LOA when ``rel``],
#: yaw, pitch [rad] of the view direction in the parent frame). Parents: ``follow`` (the boat's
#: position and heading, no heel: steady chase views), ``yacht`` (the boat itself: onboard views
#: heel with it) and ``world`` (fixed cameras placed from the course).
CAMERAS = {
    "chase": ("follow", "Chase", (-3.0, 0.0, 1.1), 0.0, math.radians(18.0)),
    "quarter": ("follow", "Leeward quarter", (-1.6, -1.8, 0.7), math.radians(45.0), math.radians(14.0)),
    "beam": ("follow", "Abeam", (0.0, 3.2, 0.9), math.radians(-90.0), math.radians(12.0)),
    "bow": ("follow", "Ahead, looking aft", (3.0, 0.6, 0.6), math.radians(180.0), math.radians(8.0)),
    "helm": ("yacht", "Helm (onboard)", (-0.36, 0.0, None), 0.0, math.radians(4.0)),
    "masthead": ("yacht", "Masthead", (None, 0.0, None), 0.0, math.radians(55.0)),
}
#: fixed cameras: committee boat at the start, windward mark looking down the course, high overview
FIXED_CAMERAS = {"committee": "Committee boat", "mark": "Windward mark", "overview": "Overview"}


def _quat_yaw_pitch(yaw, pitch):
    """q = Rz(yaw) * Ry(pitch) as (x, y, z, w): a view along +x turned by yaw (left, about z up) and
    tipped down by pitch (a positive rotation about +y, the frame's left, lowers the +x axis)."""
    cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    # (0, 0, sy, cy) * (0, sp, 0, cp)
    return (-sy * sp, cy * sp, sy * cp, cy * cp)


def camera_path(boat_id: str | None, name: str) -> str:
    """Entity path of a camera (``boat_id=None`` for the fixed ones)."""
    if boat_id is None:
        return f"race/cams/{name}"
    parent = CAMERAS[name][0]
    return f"race/boats/{boat_id}/{parent}/cams/{name}"


def _pinhole(rec, path, translation, quat):
    rec.log(path, rr.Transform3D(translation=translation, quaternion=quat), static=True)
    rec.log(path, rr.Pinhole(fov_y=math.radians(50.0), aspect_ratio=16 / 9, camera_xyz=rr.ViewCoordinates.FLU,
                             image_plane_distance=0.3), static=True)


def _log_boat_cameras(rec, base, g):
    loa, mh = g["loa"], g["mh"]
    for name, (parent, _title, (x, y, z), yaw, pitch) in CAMERAS.items():
        if name == "helm":
            pos = (x * loa, 0.0, float(g["deck"][0, 2]) + 1.7)
        elif name == "masthead":
            pos = (float(g["mast"][0, 0]), 0.0, mh * 1.02)
        else:
            pos = (x * loa, y * loa, z * loa)
        _pinhole(rec, f"{base}/{parent}/cams/{name}", pos, _quat_yaw_pitch(yaw, pitch))


def _log_fixed_cameras(rec, course, bbox):
    """Committee boat (start, looking up the first leg), windward mark (looking back down it), overview."""
    legs = course.legs
    x0, y0 = (legs[0].x0, legs[0].y0) if legs else (0.0, 0.0)
    x1, y1 = (legs[0].x1, legs[0].y1) if legs else (0.0, 1000.0)
    up = math.atan2(y1 - y0, x1 - x0)                     # ENU angle of the first leg
    span = max(bbox[2] - bbox[0], bbox[3] - bbox[1], 200.0)
    side = (math.cos(up - math.pi / 2), math.sin(up - math.pi / 2))   # to the right of the leg
    _pinhole(rec, "race/cams/committee", (x0 + 60.0 * side[0] - 40.0 * math.cos(up),
                                          y0 + 60.0 * side[1] - 40.0 * math.sin(up), 12.0),
             _quat_yaw_pitch(up, math.radians(4.0)))
    _pinhole(rec, "race/cams/mark", (x1 + 40.0 * math.cos(up), y1 + 40.0 * math.sin(up), 15.0),
             _quat_yaw_pitch(up + math.pi, math.radians(5.0)))
    cx, cy = (bbox[0] + bbox[2]) / 2, (bbox[1] + bbox[3]) / 2
    _pinhole(rec, "race/cams/overview", (cx - 0.9 * span * math.cos(up), cy - 0.9 * span * math.sin(up), 0.55 * span),
             _quat_yaw_pitch(up, math.radians(30.0)))


# -------------------------------------------------------------------------------------- laylines

def _leg_per_step(events, i, t):
    """Index of boat ``i``'s leg at each time of ``t``, from the race's 'mark' events."""
    marks = sorted((float(e[0]), int(e[5].get("leg", 0))) for e in events
                   if int(e[1]) == i and e[2] == "race" and e[3] == "mark")
    leg = np.zeros(len(t), dtype=int)
    for tm, k in marks:
        leg[t >= tm - 1e-9] = k
    return leg


def _boat_laylines(spec, course, t, tws, twd, leg):
    """Per step, the two laylines of the boat's current upwind target in the wind AT THE BOAT.

    Returns (origin (n, 3), ENU angle (n, 2), length (n,)): each layline runs from the target back
    along the reciprocal of a close-hauled heading ``twd -/+ beat(tws)`` (the yacht's VPP beat
    angle at its own TWS); length 0 on legs that are not upwind in the wind the boat has now.
    """
    from racelab.course import layline_headings, leg_type
    from racelab.sim.race import _speed_grid

    g, _, _, beat_g, _ = _speed_grid(spec.yacht)
    beat = np.interp(np.clip(np.nan_to_num(tws, nan=g[0]), g[0], g[-1]), g, beat_g)
    legs = course.legs
    k = np.clip(leg, 0, len(legs) - 1)
    tx = np.array([legs[j].x1 for j in range(len(legs))])[k]
    ty = np.array([legs[j].y1 for j in range(len(legs))])[k]
    brg = np.array([legs[j].bearing for j in range(len(legs))])[k]
    length = np.array([legs[j].length for j in range(len(legs))])[k]
    twd_ = np.nan_to_num(twd)
    upwind = np.asarray(leg_type(twd_, brg, 2.0 * beat)) == 1
    hs, hp = layline_headings(twd_, beat)
    ang = np.stack([np.arctan2(-np.cos(h), -np.sin(h)) for h in (hs, hp)], 1)   # reciprocal, ENU
    return np.stack([tx, ty, np.zeros_like(tx)], 1), ang, np.where(upwind & np.isfinite(tws), length, 0.0)


# ---------------------------------------------------------------------------------------- crew lanes

def _lanes(events, n_boats):
    """Per boat, per crew member: list of (t, state) derived from the events.

    helmsman: ``awa`` | ``heading`` | ``tacking`` | ``gybing`` (its mode and manoeuvres);
    navigator: ``beat`` -> ``tacking`` (its tack) -> ``recovering`` (the helmsman's tack_end) ->
    ``beat`` (its 'recovered'); ``approach`` / ``layline`` (status episodes), ``direct`` (sailing
    straight to the mark), ``run`` -> ``gybing`` (its gybe) -> ``run`` (its 'gybe_end'; the downwind
    strategy), ``rounding`` (a mark passed, until its next decision); tailer: its modes.
    A person's decisions (who='human') show in a ``human`` lane.
    """
    lanes = [{"helmsman": [(0.0, "awa")], "navigator": [(0.0, "beat")]} for _ in range(n_boats)]
    for t, i, who, kind, detail, _values in events:
        i = int(i)
        if not 0 <= i < n_boats:
            continue
        L = lanes[i]
        nav = L["navigator"]
        if who == "helmsman":
            if kind.endswith("_start") or kind.endswith("_switch_to_pid"):
                L["helmsman"].append((t, "tacking" if "tack" in kind else "gybing"))
            elif kind.endswith("_end"):
                L["helmsman"].append((t, "awa"))
                if nav[-1][1] in ("tacking", "gybing"):
                    nav.append((t, "recovering"))
            elif kind == "mode" and "->" in detail:
                L["helmsman"].append((t, detail.split("->", 1)[1].split(":", 1)[0].strip()))
        elif who == "navigator":
            new = {"tack": "tacking", "gybe": "gybing", "run": "run", "gybe_end": "run", "direct": "direct",
                   "direct_off": "beat",
                   "approach": "approach", "layline": "layline",
                   "cross_tack": "tacking", "clear_air_tack": "tacking", "cover_tack": "tacking",
                   "duck": "ducking", "avoid": "ducking", "hold": "holding"}.get(kind)
            if kind == "recovered" and nav[-1][1] in ("recovering", "tacking", "gybing", "rounding"):
                new = "beat"
            if new:
                nav.append((t, new))
        elif who == "human":
            L.setdefault("human", [(0.0, "sailing")])
            L["human"].append((t, kind))
        elif who == "tailer" and kind == "mode" and "->" in detail:
            L.setdefault("tailer", [(0.0, detail.split("->", 1)[0].strip())])
            L["tailer"].append((t, detail.split("->", 1)[1].split("(", 1)[0].split(":", 1)[0].strip()))
        elif who == "race" and kind == "mark":
            nav.append((t, "rounding"))
        elif who in ("race", "physics") and kind in ("finish", "aborted", "race_end"):
            for lane in L.values():
                lane.append((t, kind))
    return lanes


_STATE_COLORS = {"recovering": 0xFFA726FF, "approach": 0x26C6DAFF, "layline": 0x7E57C2FF, "rounding": 0xFFEE58FF,
                 "ducking": 0x8D6E63FF, "holding": 0x78909CFF, "sailing": 0x4CAF50FF, "awa": 0x4CAF50FF, "beat": 0x4CAF50FF, "tacking": 0xEF5350FF, "gybing": 0xAB47BCFF,
                 "heading": 0x42A5F5FF, "direct": 0x42A5F5FF, "run": 0x26A69AFF, "finish": 0x9E9E9EFF, "aborted": 0x000000FF,
                 "full": 0x4CAF50FF, "flattening": 0xFFCA28FF, "reefing": 0xFF7043FF}


def _setpoints(events, i, t_end, awa_ref0):
    """The helmsman's AWA setpoint of boat ``i`` as a step series (times, values [rad]) from its events."""
    tt, vv = [0.0], [awa_ref0]
    for e in events:
        if int(e[1]) != i or e[2] not in ("helmsman", "human") or "awa_ref" not in (e[5] or {}):
            continue
        ref = float(e[5]["awa_ref"])
        if not math.isfinite(ref) or ref == vv[-1]:
            continue
        tt += [max(float(e[0]) - 1e-6, tt[-1]), float(e[0])]
        vv += [vv[-1], ref]
    tt.append(max(t_end, tt[-1]))
    vv.append(vv[-1])
    return np.array(tt), np.array(vv)


def _event_text(who, kind, detail, values):
    nums = " ".join(f"{k}={v:.4g}" if isinstance(v, (int, float, np.floating, np.integer)) else f"{k}={v}"
                    for k, v in (values or {}).items())
    return f"[{who}] {kind}: {detail}" + (f" | {nums}" if nums else "")


# ---------------------------------------------------------------------------------------- blueprint

def blueprint(boat_ids, *, bbox=(0.0, 0.0, 1000.0, 1000.0), follow=(0.0, 0.0), track: bool = False,
              playback_speed: float = 10.0, play_state: str | None = None, focus: str | None = None,
              cameras: bool = True, view: str | None = None) -> rrb.Blueprint:
    """The default layout: 3-D view, top-down view, time series, crew lanes and the decision log.

    The 3-D view starts as a close-up of the first boat at ``follow`` (x, y) [m], its start position
    (``track=True`` makes the camera track that boat instead, but in 0.41 a tracking eye ignores the
    close-up position and frames the whole scene; in the viewer, double-click a yacht to follow it); the top-down view looks
    straight down on ``bbox`` (x0, y0, x1, y1) [m]. Both show the tracks from -inf to the cursor.
    The time panel selects ``sim_time``, playing at ``playback_speed`` x real time;
    ``play_state='following'`` starts at the end (whole tracks), e.g. for screenshots.

    With ``cameras`` the 3-D panel is a set of tabs, one per viewpoint (:data:`CAMERAS` of the
    ``focus`` boat, default the first; :data:`FIXED_CAMERAS`): each view takes over the pose of its
    camera entity, so it rides with the boat; zoom with the mouse wheel as usual. ``view`` names
    the tab shown first (a :data:`CAMERAS` or :data:`FIXED_CAMERAS` key; default the orbit view).
    """
    if view is not None and view not in CAMERAS and view not in FIXED_CAMERAS:
        from racelab.errors import ConfigError
        raise ConfigError("view", f"unknown viewpoint {view!r}; choose one of "
                                  f"{', '.join([*CAMERAS, *FIXED_CAMERAS])}")
    x0, y0, x1, y1 = bbox
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    span = max(x1 - x0, y1 - y0, 200.0)
    trail = [rrb.VisibleTimeRange("sim_time", start=rrb.TimeRangeBoundary.infinite(),
                                  end=rrb.TimeRangeBoundary.cursor_relative(seconds=0.0))]
    three_d = rrb.Spatial3DView(
        name="3-D", origin="race",
        contents=["race/course/**", "race/boats/**"], time_ranges=trail,
        eye_controls=rrb.EyeControls3D(
            kind=rrb.Eye3DKind.Orbital, eye_up=(0.0, 0.0, 1.0),
            position=(follow[0] - 45.0, follow[1] - 60.0, 35.0), look_target=(follow[0], follow[1], 8.0),
            tracking_entity=f"race/boats/{boat_ids[0]}/yacht" if (boat_ids and track) else None))
    views3d = [three_d]
    if cameras and boat_ids:
        fb = focus if focus in boat_ids else boat_ids[0]
        contents = ["race/course/**", "race/boats/**"]
        for name, (_parent, title, *_r) in CAMERAS.items():
            views3d.append(rrb.Spatial3DView(
                name=f"{title}: {fb}", origin="race", contents=contents, time_ranges=trail,
                eye_controls=rrb.EyeControls3D(kind=rrb.Eye3DKind.FirstPerson, tracking_entity=camera_path(fb, name))))
        for name, title in FIXED_CAMERAS.items():
            views3d.append(rrb.Spatial3DView(
                name=title, origin="race", contents=contents, time_ranges=trail,
                eye_controls=rrb.EyeControls3D(kind=rrb.Eye3DKind.FirstPerson,
                                               tracking_entity=camera_path(None, name))))
    top = rrb.Spatial3DView(
        name="Top-down", origin="race", contents=["race/course/**", "race/boats/**"], time_ranges=trail,
        eye_controls=rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=(cx, cy - 1e-3 * span, 1.6 * span),
                                       look_target=(cx, cy, 0.0), eye_up=(0.0, 1.0, 0.0)))
    series = [rrb.TimeSeriesView(name=f"{PLOTS[q][0]} [{PLOTS[q][1]}]", origin=f"race/plots/{q}",
                                 contents="$origin/**")
              for q in ("speed", "vmg", "heel", "rudder", "awa", "tws", "twd")]
    series.append(rrb.TimeSeriesView(name="Reef / flat / twist [-]", origin="race/plots",
                                     contents=["race/plots/reef/**", "race/plots/flat/**", "race/plots/twist/**"]))
    series.append(rrb.TimeSeriesView(name="Sheeting angle [deg]", origin="race/plots/sheet", contents="$origin/**"))
    lanes = rrb.StateTimelineView(name="Crew states", origin="race/boats",
                                  contents=[f"race/boats/{b}/crew/**" for b in boat_ids])
    log = rrb.TextLogView(name="Decisions", origin="race/log", contents="$origin/**")
    meta = rrb.TextDocumentView(name="Race", origin="race/meta", contents="$origin")
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Tabs(*views3d, active_tab=1 + [*CAMERAS, *FIXED_CAMERAS].index(view) if view else 0)
                         if len(views3d) > 1 else three_d, top,
                         row_shares=[1, 1]),
            rrb.Grid(*series, grid_columns=2),
            rrb.Vertical(lanes, log, meta, row_shares=[1, 3, 1]),
            column_shares=[2, 2, 1.4],
        ),
        rrb.TimePanel(state="collapsed", timeline="sim_time", playback_speed=playback_speed,
                      **({"play_state": play_state} if play_state else {})),
        collapse_panels=True,
    )


# -------------------------------------------------------------------------------------------- write

def _meta_text(result, complete: bool) -> str:
    sc = result.scenario
    lines = [f"# {sc.name}", "", f"- seed: {sc.seed}", f"- dt: {sc.dt} s", f"- boats: {len(sc.boats)}",
             f"- complete: {str(complete).lower()}", ""]
    if complete:
        lines += ["| boat | status | elapsed [s] | distance [m] | tacks |", "|---|---|---|---|---|"]
        for b in getattr(result, "boats", None) or []:
            get = b.get if isinstance(b, dict) else (lambda k, _b=b: getattr(_b, k, None))
            el, dist = get("elapsed_s"), get("distance_m")
            lines.append(f"| {get('name')} | {get('status')} | "
                         f"{'' if el is None else f'{el:.1f}'} | {'' if dist is None else f'{dist:.0f}'} | "
                         f"{get('tacks')} |")
    return "\n".join(lines)


def _wrap_deg(a, lo=-180.0):
    return (np.degrees(a) - lo) % 360.0 + lo


def _send_race(rec, result):
    sc, log = result.scenario, result.log
    t = np.asarray(log.t, float)
    st = np.asarray(log.states, float)
    n, nb = st.shape[0], st.shape[1]
    names = [b.name for b in sc.boats]
    times = [rr.TimeColumn("sim_time", duration=t), rr.TimeColumn("step", sequence=np.arange(n))]
    times_seg = [rr.TimeColumn("sim_time", duration=t[1:]), rr.TimeColumn("step", sequence=np.arange(1, n))]
    tws, twd = np.asarray(log.tws, float), np.asarray(log.twd, float)
    awa = np.asarray(log.awa, float)
    ctl = log.controls

    rec.log("race", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    tws_mean = float(np.nanmean(tws))
    twd_mean = float(np.arctan2(np.nanmean(np.sin(twd)), np.nanmean(np.cos(twd))))
    from racelab.sim.race import beat_target   # the first yacht's VPP beat angle, for the laylines
    bbox = _course_statics(rec, sc.course, tws_mean=tws_mean, twd_mean=twd_mean,
                           beat_angle=beat_target(sc.boats[0].yacht, tws_mean)[0])
    x = st[..., S.X]
    y = st[..., S.Y]
    bbox = (min(bbox[0], float(np.nanmin(x))), min(bbox[1], float(np.nanmin(y))),
            max(bbox[2], float(np.nanmax(x))), max(bbox[3], float(np.nanmax(y))))
    lanes = _lanes(log.events, nb)
    _log_fixed_cameras(rec, sc.course, bbox)

    for i, spec in enumerate(sc.boats):
        b = spec.name
        color = boat_color(b)
        base = f"race/boats/{b}"
        s = st[:, i, :]
        psi, phi, u, v = s[:, S.PSI], s[:, S.PHI], s[:, S.U], s[:, S.V]
        pos = np.stack([s[:, S.X], s[:, S.Y], np.zeros(n)], 1)
        # pose and moving parts
        g = _log_yacht_statics(rec, f"{base}/yacht", spec.yacht, color)
        rec.send_columns(f"{base}/yacht", times, rr.Transform3D.columns(translation=pos, quaternion=_pose_quat(psi, phi)))
        beta = -np.clip(awa[:, i] / 2, -SHEET_LIMIT, SHEET_LIMIT)
        for sail in ("main", "jib"):
            rec.send_columns(f"{base}/yacht/{sail}", times,
                             rr.Transform3D.columns(translation=np.tile(g[f"{sail}_pivot"], (n, 1)),
                                                    quaternion=_quat_z(beta)))
        rec.send_columns(f"{base}/yacht/rudder", times,
                         rr.Transform3D.columns(translation=np.tile(g["rudder_pivot"], (n, 1)),
                                                quaternion=_quat_z(np.asarray(ctl["delta"], float)[:, i])))
        rec.log(f"{base}/yacht", rr.Points3D([(0.0, 0.0, g["mh"] * 1.1)], labels=[b], colors=[color],
                                             radii=[0.01], show_labels=True), static=True)
        # the steady frame of the chase cameras: the boat's position and heading, no heel
        rec.send_columns(f"{base}/follow", times,
                         rr.Transform3D.columns(translation=pos, quaternion=_quat_z(np.pi / 2 - psi)))
        _log_boat_cameras(rec, base, g)
        # the boat's own laylines in the wind it has now: a static unit segment per side, placed at
        # the current target, turned and stretched by Transform3D columns (latest-at: only the
        # laylines at the cursor are drawn)
        origin, ang, length = _boat_laylines(spec, sc.course, t, tws[:, i], twd[:, i],
                                             _leg_per_step(log.events, i, t))
        lay_color = _shade(color, 0.9)[:3] + (150,)
        for j, side in enumerate(("starboard", "port")):
            path = f"{base}/laylines/{side}"
            rec.log(path, rr.LineStrips3D([[(0.0, 0.0, 0.05), (1.0, 0.0, 0.05)]], colors=[lay_color],
                                          radii=[rr.Radius.ui_points(1.2)]), static=True)
            rec.send_columns(path, times, rr.Transform3D.columns(
                translation=origin, quaternion=_quat_z(ang[:, j]),
                scale=np.stack([np.maximum(length, 1e-3), np.ones(n), np.ones(n)], 1)))
        # track: one two-point segment per step
        if n > 1:
            rec.log(f"{base}/track", rr.LineStrips3D.from_fields(colors=[color], radii=[0.4]), static=True)
            rec.send_columns(f"{base}/track", times_seg,
                             rr.LineStrips3D.columns(strips=np.stack([pos[:-1], pos[1:]], 1)))
        # true wind at the boat: a static unit arrow (boat-independent, world axes) moved, turned and
        # stretched by Transform3D columns, so only the arrow at the cursor is drawn (transforms are
        # latest-at, whereas temporal Arrows3D would pile up under the -inf..cursor range). It floats
        # above the masthead, points downwind, 10 m per knot.
        L = 10.0 * tws[:, i] / KNOT
        downwind = np.pi / 2 - (twd[:, i] + np.pi)          # ENU angle of the downwind direction
        rec.log(f"{base}/wind", rr.Arrows3D(vectors=[(1.0, 0.0, 0.0)], origins=[(-0.5, 0.0, 0.0)],
                                            colors=[(120, 170, 255, 255)], radii=[0.01]), static=True)
        rec.send_columns(f"{base}/wind", times,
                         rr.Transform3D.columns(translation=pos + np.array([0.0, 0.0, g["mh"] * 1.3]),
                                                quaternion=_quat_z(downwind),
                                                scale=np.stack([L, 0.6 * L / 10.0 + 1.0, np.ones(n)], 1)))
        # scalars
        s_, c_ = np.sin(psi), np.cos(psi)
        xdot, ydot = u * s_ + v * c_, u * c_ - v * s_
        series = {
            "speed": u / KNOT,
            "vmg": (xdot * np.sin(twd[:, i]) + ydot * np.cos(twd[:, i])) / KNOT,
            "heel": np.degrees(phi),
            "rudder": np.degrees(np.asarray(ctl["delta"], float)[:, i]),
            "awa": _wrap_deg(awa[:, i]),
            "tws": tws[:, i] / KNOT,
            "twd": np.degrees(twd[:, i]) % 360.0,
            "reef": np.asarray(ctl["reef"], float)[:, i],
            "flat": np.asarray(ctl["flat"], float)[:, i],
            "twist": np.asarray(ctl["twist"], float)[:, i],
            "sheet": np.degrees(beta),
        }
        for q, vals in series.items():
            path = f"race/plots/{q}/{b}"
            rec.log(path, rr.SeriesLines(colors=[color], names=[b], widths=[1.5]), static=True)
            rec.send_columns(path, times, rr.Scalars.columns(scalars=vals))
        # the polar's target speed beside the boat speed, and the helmsman's AWA setpoint beside the AWA
        from racelab.sim.race import target_speed
        twa = np.mod(twd[:, i] - psi + np.pi, 2 * np.pi) - np.pi
        path = f"race/plots/speed/{b}/target"
        rec.log(path, rr.SeriesLines(colors=[_shade(color, 0.6)], names=[f"{b} target"], widths=[1.0]), static=True)
        rec.send_columns(path, times, rr.Scalars.columns(scalars=target_speed(spec.yacht, tws[:, i], twa) / KNOT))
        st_t, st_v = _setpoints(log.events, i, float(t[-1]), spec.crew.awa_ref * (1.0 if twa[0] >= 0 else -1.0))
        path = f"race/plots/awa/{b}/setpoint"
        rec.log(path, rr.SeriesLines(colors=[_shade(color, 0.6)], names=[f"{b} awa_ref"], widths=[1.0]), static=True)
        rec.send_columns(path, [rr.TimeColumn("sim_time", duration=st_t),
                                rr.TimeColumn("step", sequence=np.searchsorted(t, st_t - 1e-9))],
                         rr.Scalars.columns(scalars=np.degrees(st_v)))
        # crew state lanes
        for who, lane in lanes[i].items():
            path = f"{base}/crew/{who}"
            states = sorted({st_ for _, st_ in lane})
            rec.log(path, rr.StateConfiguration(values=states, labels=[f"{who}: {x_}" for x_ in states],
                                                colors=np.array([_STATE_COLORS.get(x_, 0x90A4AEFF) for x_ in states],
                                                                 dtype=np.uint32)),
                    static=True)
            lt = np.array([tt for tt, _ in lane], float)
            rec.send_columns(path, [rr.TimeColumn("sim_time", duration=lt),
                                    rr.TimeColumn("step", sequence=np.searchsorted(t, lt - 1e-9))],
                             rr.StateChange.columns(state=[x_ for _, x_ in lane]))

    # decision log, one TextLog entity per boat (race/log/race for fleet-wide events)
    by_path: dict[str, list] = {}
    for ev in log.events:
        tt, i, who, kind, detail, values = ev
        i = int(i)
        path = f"race/log/{names[i]}" if 0 <= i < nb else "race/log/race"
        by_path.setdefault(path, []).append((float(tt), _event_text(who, kind, detail, values),
                                             _LEVELS.get(who, "INFO")))
    for path, rows in by_path.items():
        lt = np.array([r_[0] for r_ in rows])
        rec.send_columns(path, [rr.TimeColumn("sim_time", duration=lt),
                                rr.TimeColumn("step", sequence=np.searchsorted(t, lt - 1e-9))],
                         rr.TextLog.columns(text=[r_[1] for r_ in rows], level=[r_[2] for r_ in rows]))
    return bbox


def write_rrd(result, path, *, recording_id=None) -> Path:
    """Write ``result`` (a :class:`racelab.sim.race.RaceResult`) to the Rerun file ``path``.

    Atomic: written to a temporary file beside ``path`` and moved into place when complete. The
    recording id defaults to ``"{scenario name}-seed{seed}"`` (stable across reruns of the same race).
    Returns the destination path.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    sc = result.scenario
    rid = recording_id if recording_id is not None else f"{sc.name}-seed{sc.seed}"
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    names = [b.name for b in sc.boats]
    st = np.asarray(result.log.states, float)
    bbox = (float(np.nanmin(st[..., S.X])), float(np.nanmin(st[..., S.Y])),
            float(np.nanmax(st[..., S.X])), float(np.nanmax(st[..., S.Y])))
    rec = rr.RecordingStream(APP_ID, recording_id=rid)
    rec.set_log_time_enabled(False)
    rec.set_log_tick_enabled(False)
    try:
        # the course widens the bbox; the blueprint is computed from the boats' extent plus the course
        course_pts = _course_points(sc.course)
        if len(course_pts):
            bbox = (min(bbox[0], course_pts[:, 0].min()), min(bbox[1], course_pts[:, 1].min()),
                    max(bbox[2], course_pts[:, 0].max()), max(bbox[3], course_pts[:, 1].max()))
        follow = (float(st[0, 0, S.X]), float(st[0, 0, S.Y])) if st.size else (0.0, 0.0)
        rec.save(tmp, default_blueprint=blueprint(names, bbox=bbox, follow=follow))
        rec.send_recording_name(f"{sc.name} (seed {sc.seed})")
        rec.log("race/meta", rr.TextDocument(_meta_text(result, False), media_type="text/markdown"), static=True)
        _send_race(rec, result)
        rec.log("race/meta", rr.TextDocument(_meta_text(result, True), media_type="text/markdown"), static=True)
        rec.log("race/meta/json", rr.TextDocument(json.dumps({**_meta_json(result), "bbox": list(bbox),
                                                              "follow": list(follow)}, default=_json_default),
                                                  media_type="text/plain"), static=True)
        rec.flush()
        rec.disconnect()
        os.replace(tmp, path)
    except BaseException:
        try:
            rec.disconnect()
        finally:
            tmp.unlink(missing_ok=True)
        raise
    return path


def save_blueprint(rrd_path, out_path, *, view: str | None = None, focus: str | None = None,
                   play_state: str | None = None) -> Path:
    """Write a blueprint file (``.rbl``) for the recording ``rrd_path`` with the tab ``view`` open
    on the boat ``focus`` (names from the recording's own ``race/meta/json``): ``rerun race.rrd x.rbl``."""
    from rerun.chunk import RrdReader

    meta = None
    for chunk in RrdReader(str(rrd_path)).store().stream():
        if str(chunk.entity_path).lstrip("/") == "race/meta/json":
            rb = chunk.to_record_batch()
            col = next(c for c in rb.schema.names if c.endswith(":text"))
            meta = json.loads(rb.column(col).to_pylist()[-1][0])
    if meta is None:
        from racelab.errors import ConfigError
        raise ConfigError("RACE", f"{rrd_path}: no race/meta/json in the recording (not a racelab .rrd?)")
    names = list(meta["boats"])
    if focus is not None and focus not in names:
        from racelab.errors import ConfigError
        raise ConfigError("--focus", f"no boat {focus!r} in this race (boats: {', '.join(names)})")
    bp = blueprint(names, bbox=tuple(meta.get("bbox", (0.0, 0.0, 1000.0, 1000.0))),
                   follow=tuple(meta.get("follow", (0.0, 0.0))), view=view, focus=focus, play_state=play_state)
    out_path = Path(out_path)
    bp.save(APP_ID, str(out_path))
    return out_path


def _course_points(course):
    pts = []
    for obj in (course.start, getattr(course, "finish", None), *(getattr(course, "marks", ()) or ())):
        if obj is None:
            continue
        if hasattr(obj, "x1"):
            pts += [(obj.x1, obj.y1), (obj.x2, obj.y2)]
        else:
            pts.append((obj.x, obj.y))
    return np.array(pts, float).reshape(-1, 2)


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def _meta_json(result):
    sc = result.scenario
    return {"scenario": sc.name, "seed": sc.seed, "dt": sc.dt, "boats": [b.name for b in sc.boats],
            "results": getattr(result, "boats", None), "complete": True}
