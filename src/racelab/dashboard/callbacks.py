"""Callbacks: thin glue between the layout (:mod:`.app`), the data layer (:mod:`.data`) and the figure
builders (:mod:`.figures`). No file access and no analysis here; errors become messages on the page.
"""

from __future__ import annotations

import base64
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
from dash import ALL, Input, Output, Patch, State, callback_context, dcc, html, no_update
from dash.dash_table.Format import Format, Scheme
from dash.exceptions import PreventUpdate

from racelab.dashboard import figures as F
from racelab.dashboard import setup_form as S
from racelab.dashboard.data import RaceStore, RecordingUnreadable, builtin_scenarios, builtin_yachts, read_toml_resource
from racelab.dashboard.export import MIME, figure_bytes
from racelab.errors import ConfigError

__all__ = ["register", "table_payload"]

_PROCS: dict[int, S.RaceProcess] = {}


def table_payload(df: pd.DataFrame) -> tuple[list[dict], list[dict]]:
    """DataTable ``data`` and ``columns`` for a DataFrame (numbers formatted, NaN as blank)."""
    if df is None:
        return [], []
    df = df.copy()
    cols = []
    for c in df.columns:
        col = {"name": str(c), "id": str(c)}
        if pd.api.types.is_float_dtype(df[c]):
            col.update(type="numeric", format=Format(precision=3, scheme=Scheme.fixed))
        elif pd.api.types.is_bool_dtype(df[c]):
            df[c] = df[c].map(lambda v: "yes" if v else "no")
        elif not pd.api.types.is_numeric_dtype(df[c]):
            df[c] = df[c].map(lambda v: v if v is None or isinstance(v, (str, int, float)) else str(v))
        cols.append(col)
    df = df.astype(object).where(pd.notna(df), None)
    return df.to_dict("records"), cols


def _safe(fn):
    """Run a page builder; data errors become a message (the rest of the app keeps working)."""
    try:
        return fn(), ""
    except (ConfigError, RecordingUnreadable, KeyError, OSError, ValueError) as exc:
        return None, f"{type(exc).__name__}: {exc}"


def _pool(store: RaceStore, paths: list[str], name: str, **params) -> pd.DataFrame:
    """A table over several races: boat ids prefixed with the run id when there is more than one race."""
    parts = []
    for p in paths:
        t = store.table(p, name, **params).copy()
        race = store.race(p)
        t.insert(0, "race", race.run_id)
        if len(paths) > 1 and "boat_id" in t.columns:
            t["boat_id"] = race.run_id + "/" + t["boat_id"].astype(str)
        parts.append(t)
    full = [p for p in parts if len(p)]
    if full:
        return pd.concat(full, ignore_index=True)
    return parts[0].iloc[:0] if parts else pd.DataFrame()  # no rows: keep the columns (the table shows its header)


def register(app, store: RaceStore) -> None:  # noqa: C901 (one function per page, registered here)
    pages = app._racelab_pages

    # ------------------------------------------------------------------ navigation and race selection
    @app.callback(Output("page", "children"), Input("tabs", "value"))
    def render_page(tab):
        build = pages.get(tab)
        if build is None:
            return html.Div(f"unknown page {tab!r}")
        return html.Div([dcc.Store(id=f"{tab}-init", data=1), build()], id=f"page-{tab}")

    @app.callback(Output({"type": "table", "name": "races"}, "data"), Output({"type": "table", "name": "races"}, "columns"),
                  Output({"type": "table", "name": "races"}, "selected_rows"),
                  Output({"type": "table", "name": "unreadable"}, "data"),
                  Output({"type": "table", "name": "unreadable"}, "columns"),
                  Output({"type": "table", "name": "sweeps"}, "data"), Output({"type": "table", "name": "sweeps"}, "columns"),
                  Input("races-refresh", "n_clicks"), State("selected-races", "data"))
    def list_races(_n, selected):
        races, bad, sweeps = store.scan()
        races = races[[c for c in races.columns if c != "path"] + ["path"]]
        data, cols = table_payload(races)
        sel = [i for i, p in enumerate(races["path"]) if p in (selected or [])]
        return (data, cols, sel, *table_payload(bad), *table_payload(sweeps))

    @app.callback(Output("selected-races", "data"), Input({"type": "table", "name": "races"}, "selected_rows"),
                  State({"type": "table", "name": "races"}, "data"), prevent_initial_call=True)
    def select_races(rows, data):
        if data is None:
            raise PreventUpdate
        paths = [data[i]["path"] for i in sorted(rows or []) if i < len(data)]
        for p in paths:  # compute the pages' tables in the background while the user looks
            store.warm(p)
        return paths

    @app.callback(Output("active-race", "options"), Output("active-race", "value"), Input("selected-races", "data"),
                  State("active-race", "value"))
    def race_menu(selected, current):
        opts = []
        for p in selected or []:
            opts.append({"label": f"{Path(p).name}  ({Path(p).parent.name})", "value": p})
        vals = [o["value"] for o in opts]
        return opts, (current if current in vals else (vals[0] if vals else None))

    @app.callback(Output("header-info", "children"), Input("active-race", "value"))
    def header_info(path):
        if not path:
            return "no race selected"
        race, err = _safe(lambda: store.race(path))
        if err:
            return err
        m = race.meta.iloc[0]
        return f"{m['title']} | {len(race.boats)} boats | {m['t_end_s']:.0f} s | {'complete' if bool(race.meta['complete'].all()) else 'INCOMPLETE'}"

    # ------------------------------------------------------------------ overview
    def _course(path):
        return store.table(path, "tracks"), store.table(path, "course"), store.table(path, "laylines")

    @app.callback(Output({"type": "graph", "name": "course"}, "figure"), Output("overview-time", "min"),
                  Output("overview-time", "max"), Output("overview-time", "value"), Output("overview-time", "marks"),
                  Output("overview-title", "children"),
                  Output({"type": "table", "name": "results"}, "data"), Output({"type": "table", "name": "results"}, "columns"),
                  Output({"type": "table", "name": "legs"}, "data"), Output({"type": "table", "name": "legs"}, "columns"),
                  Output({"type": "table", "name": "crews"}, "data"), Output({"type": "table", "name": "crews"}, "columns"),
                  Input("overview-init", "data"), Input("active-race", "value"))
    def overview(_init, path):
        if not path:
            return (F.empty_figure("tick a race on the Races page"), 0, 1, 0, {}, "no race", [], [], [], [], [], [])

        def build():
            race = store.race(path)
            tracks, course, lay = _course(path)
            t1 = float(tracks["time_s"].max())
            fig = F.course_figure(tracks, course, lay, t=0.0, boats=race.boats)
            marks = {int(v): f"{v:.0f} s" for v in np.linspace(0, t1, 6)}
            title = f"{race.run_id}: {race.meta['title'].iloc[0]}"
            return (fig, 0, t1, 0, marks, title, *table_payload(store.table(path, "results")),
                    *table_payload(store.table(path, "legs")), *table_payload(store.table(path, "crews")))

        out, err = _safe(build)
        if err:
            return (F.empty_figure(err), 0, 1, 0, {}, err, [], [], [], [], [], [])
        return out

    @app.callback(Output({"type": "graph", "name": "course"}, "figure", allow_duplicate=True),
                  Output("overview-time-label", "children"),
                  Input("overview-time", "value"), State("active-race", "value"), prevent_initial_call=True)
    def move_boats(t, path):
        if not path or t is None:
            raise PreventUpdate
        tracks = store.table(path, "tracks")
        pos = F.positions_at(tracks, float(t))
        colors = F.boat_colors(store.race(path).boats)
        tr = F.positions_trace(pos, colors)
        p = Patch()
        p["data"][-1]["x"] = list(tr.x)
        p["data"][-1]["y"] = list(tr.y)
        p["data"][-1]["marker"]["angle"] = list(tr.marker.angle)
        p["data"][-1]["hovertext"] = list(tr.hovertext)
        twd = float(np.arctan2(np.sin(pos["twd"]).mean(), np.cos(pos["twd"]).mean()))
        tws = float(pos["tws"].mean()) * 3600 / 1852
        p["layout"]["annotations"][0] = F.wind_annotation(twd, tws)
        p["layout"]["annotations"][1]["text"] = f"wind {math.degrees(twd) % 360:.0f} deg, {tws:.1f} kn   t = {float(t):.0f} s"
        return p, f"t = {float(t):.0f} s"

    @app.callback(Output("overview-timer", "disabled"), Output("overview-play", "children"),
                  Input("overview-play", "n_clicks"), prevent_initial_call=True)
    def play(n):
        running = bool(n % 2)
        return not running, ("Pause" if running else "Play")

    @app.callback(Output("overview-time", "value", allow_duplicate=True), Input("overview-timer", "n_intervals"),
                  State("overview-time", "value"), State("overview-time", "max"), prevent_initial_call=True)
    def tick(_n, t, t1):
        t = (t or 0) + max(1.0, (t1 or 1) / 100)
        return 0 if t > (t1 or 0) else t

    # ------------------------------------------------------------------ Lead / Leverage
    @app.callback(Output("ll-a", "options"), Output("ll-a", "value"), Output("ll-b", "options"), Output("ll-b", "value"),
                  Output("ll-ref", "options"), Output("ll-ref", "value"),
                  Input("leadlev-init", "data"), Input("active-race", "value"))
    def ll_boats(_init, path):
        if not path:
            return [], None, [], None, [], None
        race, err = _safe(lambda: store.race(path))
        if err:
            return [], None, [], None, [], None
        b = race.boats
        return b, b[0], b, (b[1] if len(b) > 1 else b[0]), b, b[0]

    @app.callback(Output({"type": "graph", "name": "leadlev"}, "figure"), Output("ll-msg", "children"),
                  Output("table-params", "data", allow_duplicate=True),
                  Input("ll-a", "value"), Input("ll-b", "value"), State("active-race", "value"), prevent_initial_call=True)
    def ll_pair(a, b, path):
        params = Patch()
        params["pair"] = {"a": a, "b": b}
        if not path or not a or not b:
            return F.empty_figure("pick a race and two boats"), "", params
        if a == b:
            return F.empty_figure("pick two different boats"), "pick two different boats", params

        def build():
            race = store.race(path)
            dec = store.table(path, "decisions")
            return F.leadlev_figure(store.table(path, "pair", a=a, b=b), store.table(path, "tacks"), dec, boats=race.boats)

        fig, err = _safe(build)
        return (fig if fig is not None else F.empty_figure(err)), err, params

    @app.callback(Output({"type": "graph", "name": "fleet"}, "figure"), Output("table-params", "data", allow_duplicate=True),
                  Input("ll-ref", "value"), State("active-race", "value"), prevent_initial_call=True)
    def ll_fleet(ref, path):
        params = Patch()
        params["fleet"] = {"reference": ref}
        if not path or not ref:
            return F.empty_figure("pick a race and a reference boat"), params
        fig, err = _safe(lambda: F.fleet_figure(store.table(path, "fleet", reference=ref), store.table(path, "tacks"),
                                                boats=store.race(path).boats))
        return (fig if fig is not None else F.empty_figure(err)), params

    # ------------------------------------------------------------------ tacks
    def _paths(selected, active):
        paths = list(selected or [])
        if active and active not in paths:
            paths.insert(0, active)
        return paths

    @app.callback(Output({"type": "table", "name": "tacks"}, "data"), Output({"type": "table", "name": "tacks"}, "columns"),
                  Output("tacks-title", "children"),
                  Input("tacks-init", "data"), Input("selected-races", "data"), Input("active-race", "value"))
    def tacks_table(_init, selected, active):
        paths = _paths(selected, active)
        t, err = _safe(lambda: _pool(store, paths, "tacks"))
        if err:
            return [], [], err
        return (*table_payload(t), f"{len(t)} tacks in {len(paths)} race(s)" if paths else "no race selected")

    @app.callback(Output({"type": "graph", "name": "tack-dist"}, "figure"), Output({"type": "graph", "name": "tack-source"}, "figure"),
                  Input("tacks-metric", "value"), Input("tacks-by", "value"), Input("selected-races", "data"),
                  Input("active-race", "value"))
    def tacks_dist(metric, by, selected, active):
        t, err = _safe(lambda: _pool(store, _paths(selected, active), "tacks"))
        if err or t is None or t.empty:
            f = F.empty_figure(err or "no tacks")
            return f, f
        return F.tack_distribution_figure(t, metric, by), F.tack_distribution_figure(t, metric, "source")

    @app.callback(Output({"type": "graph", "name": "traces"}, "figure"), Input("traces-y", "value"), Input("traces-by", "value"),
                  Input("selected-races", "data"), Input("active-race", "value"))
    def tacks_traces(y, by, selected, active):
        def build():
            paths = _paths(selected, active)
            return F.aligned_traces_figure(_pool(store, paths, "traces"), _pool(store, paths, "tacks"), y=y, color_by=by)

        fig, err = _safe(build)
        return fig if fig is not None else F.empty_figure(err)

    # ------------------------------------------------------------------ tack on header
    def _hdr_params(thr, settle):
        return {"threshold_deg": thr if thr not in (None, "") else None,
                "settle_s": float(settle) if settle not in (None, "") else 10.0}

    @app.callback(Output({"type": "table", "name": "header-summary"}, "data"),
                  Output({"type": "table", "name": "header-summary"}, "columns"),
                  Output({"type": "graph", "name": "hdr-hist"}, "figure"),
                  Output({"type": "graph", "name": "hdr-liftlag"}, "figure"),
                  Output({"type": "table", "name": "tack-on-header"}, "data"),
                  Output({"type": "table", "name": "tack-on-header"}, "columns"),
                  Output({"type": "table", "name": "missed"}, "data"), Output({"type": "table", "name": "missed"}, "columns"),
                  Output({"type": "graph", "name": "agreement"}, "figure"),
                  Output({"type": "table", "name": "agreement"}, "data"), Output({"type": "table", "name": "agreement"}, "columns"),
                  Output("hdr-title", "children"), Output("hdr-msg", "children"),
                  Input("headers-init", "data"), Input("selected-races", "data"), Input("active-race", "value"),
                  Input("hdr-threshold", "value"), Input("hdr-settle", "value"))
    def headers_page(_init, selected, active, thr, settle):
        paths = _paths(selected, active)
        kw = _hdr_params(thr, settle)

        def build():
            toh = _pool(store, paths, "tack_on_header", **kw)
            summary = _pool(store, paths, "header_summary", **kw)
            missed = _pool(store, paths, "missed_headers", **kw)
            agree = _pool(store, paths, "agreement")
            return toh, summary, missed, agree

        out, err = _safe(build)
        if err:
            e = F.empty_figure(err)
            return [], [], e, e, [], [], [], [], e, [], [], "", err
        toh, summary, missed, agree = out
        if toh.empty:
            e = F.empty_figure("no tack decisions" if paths else "no race selected")
            return (*table_payload(summary), e, e, [], [], *table_payload(missed), F.agreement_figure(agree),
                    *table_payload(agree), "", "")
        return (*table_payload(summary), F.header_hist_figure(toh), F.lift_lag_figure(summary, toh),
                *table_payload(toh), *table_payload(missed), F.agreement_figure(agree), *table_payload(agree),
                f"{len(toh)} tack decisions, {len(missed)} missed headers in {len(paths)} race(s)", "")

    @app.callback(Output("hdr-boats", "options"), Output("hdr-boats", "value"), Input("headers-init", "data"),
                  Input("active-race", "value"))
    def hdr_boats(_init, path):
        if not path:
            return [], []
        race, err = _safe(lambda: store.race(path))
        return ([], []) if err else (race.boats, race.boats[:1])

    @app.callback(Output({"type": "graph", "name": "hdr-timeline"}, "figure"), Input("headers-init", "data"),
                  Input("hdr-boats", "value"), Input("hdr-threshold", "value"), Input("hdr-settle", "value"),
                  State("active-race", "value"))
    def hdr_timeline(_init, boats, thr, settle, path):
        # runs on the page's first render in parallel with hdr_boats (not after it): with no boats
        # chosen yet it draws hdr_boats' default, the first boat, so the page is drawn in one round trip
        if not path:
            return F.empty_figure("no race selected")
        kw = _hdr_params(thr, settle)
        if boats is None:
            race, err = _safe(lambda: store.race(path))
            boats = [] if err else race.boats[:1]

        def build():
            series = store.table(path, "header_series", settle_s=kw["settle_s"])
            toh = store.table(path, "tack_on_header", **kw)
            missed = store.table(path, "missed_headers", **kw)
            return F.header_timeline_figure(series, toh, missed, boats=boats or None,
                                            threshold_deg=float(thr) if thr not in (None, "") else None)

        fig, err = _safe(build)
        return fig if fig is not None else F.empty_figure(err)

    # ------------------------------------------------------------------ decisions
    @app.callback(Output("dec-boats", "options"), Output("dec-boats", "value"), Output("dec-kinds", "options"),
                  Input("decisions-init", "data"), Input("active-race", "value"), Input("dec-actions", "value"))
    def dec_options(_init, path, actions):
        if not path:
            return [], [], []
        d, err = _safe(lambda: store.table(path, "decisions", actions=bool(actions)))
        if err:
            return [], [], []
        return store.race(path).boats, store.race(path).boats, sorted(pd.unique(d["kind"]).tolist())

    def _filtered(path, boats, sources, kinds, actions):
        d = store.table(path, "decisions", actions=bool(actions))
        if boats:
            d = d[d["boat_id"].isin(boats)]
        d = d[d["source"].isin(sources or [])]
        if kinds:
            d = d[d["kind"].isin(kinds)]
        return d

    @app.callback(Output({"type": "graph", "name": "decisions"}, "figure"),
                  Output({"type": "table", "name": "decisions"}, "data"), Output({"type": "table", "name": "decisions"}, "columns"),
                  Output("dec-count", "children"),
                  Input("dec-boats", "value"), Input("dec-sources", "value"), Input("dec-kinds", "value"),
                  Input("dec-actions", "value"), Input("dec-selected", "data"), State("active-race", "value"))
    def dec_timeline(boats, sources, kinds, actions, selected, path):
        if not path:
            return F.empty_figure("no race selected"), [], [], ""
        d, err = _safe(lambda: _filtered(path, boats, sources, kinds, actions))
        if err:
            return F.empty_figure(err), [], [], err
        cols = ["seq", "time_s", "boat_id", "who", "source", "kind", "detail", "rule", "header_deg", "x", "y"]
        return (F.decisions_timeline_figure(d, selected), *table_payload(d[[c for c in cols if c in d.columns]]),
                f"{len(d)} decisions shown")

    @app.callback(Output("dec-selected", "data"), Input({"type": "graph", "name": "decisions"}, "clickData"),
                  Input({"type": "table", "name": "decisions"}, "active_cell"),
                  State({"type": "table", "name": "decisions"}, "derived_viewport_data"), prevent_initial_call=True)
    def dec_select(click, cell, rows):
        trig = callback_context.triggered_id
        if isinstance(trig, dict) and trig.get("type") == "graph" and click and click.get("points"):
            cd = click["points"][0].get("customdata")
            if cd is not None:
                return int(cd[0] if isinstance(cd, list) else cd)
        if isinstance(trig, dict) and trig.get("type") == "table" and cell and rows and cell["row"] < len(rows):
            return int(rows[cell["row"]]["seq"])
        raise PreventUpdate

    @app.callback(Output({"type": "graph", "name": "dec-where"}, "figure"), Output("dec-detail", "children"),
                  Input("dec-selected", "data"), Input("decisions-init", "data"), State("active-race", "value"))
    def dec_where(seq, _init, path):
        if not path:
            return F.empty_figure("no race selected"), ""

        def build():
            tracks, course, lay = _course(path)
            d = store.table(path, "decisions", actions=True)
            row = d[d["seq"] == seq] if seq is not None else d.iloc[:0]
            if row.empty:
                return (F.course_figure(tracks, course, lay, boats=store.race(path).boats, focus=True, height=520),
                        "click a decision (timeline or table) to see where it was taken")
            r = row.iloc[0]
            hl = {"x": r["x"], "y": r["y"], "text": f"#{r['seq']} {r['who']} {r['kind']}"}
            fig = F.course_figure(tracks, course, lay, t=float(r["time_s"]), highlight=hl, boats=store.race(path).boats,
                                  focus=True, height=520)
            txt = (f"#{int(r['seq'])} at t = {r['time_s']:.1f} s, boat {r['boat_id']}: {r['who']} / {r['kind']} "
                   f"({r['source']})\n{r['detail']}\nposition x = {r['x']:.0f} m, y = {r['y']:.0f} m")
            return fig, txt

        out, err = _safe(build)
        return out if out is not None else (F.empty_figure(err), err)

    # ------------------------------------------------------------------ set-up
    def _base(name):
        files = builtin_scenarios()
        if name not in files:
            raise ConfigError("scenario", f"unknown built-in scenario {name!r}; allowed: {', '.join(files)}")
        sc = read_toml_resource(files[name])
        ya = {k: read_toml_resource(p) for k, p in builtin_yachts().items()}
        return sc, ya

    @app.callback(Output("setup-form", "children"), Output("setup-name", "value"), Output("setup-out", "value"),
                  Input("setup-scenario", "value"))
    def setup_form(name):
        if not name:
            return html.Div("no built-in scenarios found"), "", ""
        sc, ya = _base(name)
        fields = S.scenario_fields(sc, ya)
        stages = []
        for k, title in enumerate(S.STAGES):
            rows = []
            for f in (f for f in fields if f.stage == k):
                v = S.field_value(f, sc, ya)          # the file's value, or the loader's default
                fid = {"type": "setup-field", "path": f.path}
                if f.kind == "choice":
                    ctl = dcc.Dropdown(id=fid, options=list(f.choices), value=v,
                                       clearable=f.optional and f.default is None, style={"width": "200px"})
                else:
                    ctl = dcc.Input(id=fid, type="number" if f.kind in ("float", "int") else "text",
                                    value=v, debounce=True, style={"width": "200px"})
                rows.append(html.Div([html.Label(f.label, style={"width": "330px"}), ctl,
                                      html.Span(f.hint(), style={"color": "#777", "marginLeft": "8px"}),
                                      html.Code(f.path, style={"color": "#999", "marginLeft": "8px", "fontSize": "11px"})],
                                     style={"display": "flex", "alignItems": "center", "margin": "2px 0"}))
            stages.append(html.Details([html.Summary(html.B(title)), html.Div(rows)], open=k == 0,
                                       style={"border": "1px solid #ddd", "borderRadius": "6px", "padding": "6px",
                                              "margin": "6px 0", "background": "#fff"}, id=f"setup-stage-{k + 1}"))
        out = str(store.roots[0]) if store.roots else "recordings"
        return stages, f"{name}_edited", out

    @app.callback(Output("setup-msg", "children"), Output("setup-status", "children", allow_duplicate=True),
                  Output("setup-timer", "disabled", allow_duplicate=True),
                  Input("setup-check", "n_clicks"), Input("setup-save", "n_clicks"), Input("setup-run", "n_clicks"),
                  State("setup-scenario", "value"), State("setup-name", "value"), State("setup-dir", "value"),
                  State("setup-out", "value"),
                  State({"type": "setup-field", "path": ALL}, "value"), State({"type": "setup-field", "path": ALL}, "id"),
                  prevent_initial_call=True)
    def setup_action(_c, _s, _r, name, new_name, folder, out_dir, values, ids):
        trig = callback_context.triggered_id
        try:
            sc, ya = _base(name)
            fields = S.scenario_fields(sc, ya)
            vals = {i["path"]: v for i, v in zip(ids, values, strict=True)}
            new_sc, new_ya, errors = S.apply_values(sc, ya, fields, vals)
            if new_name:
                new_sc["name"] = new_name
            if errors:
                return "Not valid:\n" + "\n".join(errors), no_update, no_update
            if trig == "setup-check":
                return "OK: every field is within its allowed range.", no_update, no_update
            path = S.save_scenario(new_sc, new_ya, ya, folder or "scenarios", new_name or None)
            if trig == "setup-save":
                return f"saved {path}", no_update, no_update
            out = Path(out_dir or (store.roots[0] if store.roots else "recordings"))
            proc = S.RaceProcess(path, out)
            _PROCS[0] = proc
            return f"saved {path}; started the race", proc.status(), False
        except ConfigError as exc:
            return f"Not valid:\n{exc}", no_update, no_update
        except OSError as exc:
            return f"cannot write: {exc}", no_update, no_update

    @app.callback(Output("setup-status", "children"), Output("setup-timer", "disabled"), Input("setup-timer", "n_intervals"),
                  prevent_initial_call=True)
    def setup_status(_n):
        proc = _PROCS.get(0)
        if proc is None:
            return "", True
        return proc.status(), proc.returncode is not None

    # ------------------------------------------------------------------ MultiSim
    @app.callback(Output("ms-sweep", "options"), Output("ms-sweep", "value"), Output("ms-msg", "children"),
                  Input("multisim-init", "data"))
    def ms_list(_init):
        _, _, sweeps = store.scan()
        if sweeps.empty:
            return [], None, "no sweep.parquet in the recordings folders (racelab sweeps write one row per run)"
        return list(sweeps["path"]), sweeps["path"].iloc[0], ""

    @app.callback(Output("ms-x", "options"), Output("ms-x", "value"), Output("ms-y", "options"), Output("ms-y", "value"),
                  Output("ms-z", "options"), Output("ms-z", "value"),
                  Output({"type": "table", "name": "sweep"}, "data"), Output({"type": "table", "name": "sweep"}, "columns"),
                  Input("ms-sweep", "value"))
    def ms_columns(path):
        if not path:
            return [], None, [], None, [], None, [], []
        df, err = _safe(lambda: store.sweep(path))
        if err:
            return [], None, [], None, [], None, [], []
        num = [c for c in df.columns if pd.api.types.is_numeric_dtype(df[c])]
        results = [c for c in num if re.search(r"(time|_s$|elapsed|rank|distance|tacks|t90)", c) and c != "seed"]
        factors = [c for c in df.columns if c not in results and c not in ("seed", "run_id", "path")]
        z = "race_time_s" if "race_time_s" in df.columns else (results[0] if results else None)
        x = factors[0] if factors else None
        y = factors[1] if len(factors) > 1 else None
        return (factors, x, factors, y, results or num, z, *table_payload(df))

    @app.callback(Output({"type": "graph", "name": "sweep"}, "figure"), Input("ms-x", "value"), Input("ms-y", "value"),
                  Input("ms-z", "value"), Input("ms-kind", "value"), State("ms-sweep", "value"))
    def ms_figure(x, y, z, kind, path):
        if not path:
            return F.empty_figure("no sweep table")
        df, err = _safe(lambda: store.sweep(path))
        return F.sweep_figure(df, x, y, z or "race_time_s", kind) if df is not None else F.empty_figure(err)

    # ------------------------------------------------------------------ export (every page)
    @app.callback(Output("download", "data"), Output("export-msg", "children"),
                  Input("export-fig-btn", "n_clicks"), Input("export-csv-btn", "n_clicks"),
                  State("export-fig", "value"), State("export-fmt", "value"), State("export-table", "value"),
                  State({"type": "graph", "name": ALL}, "figure"), State({"type": "graph", "name": ALL}, "id"),
                  State({"type": "table", "name": ALL}, "derived_virtual_data"),
                  State({"type": "table", "name": ALL}, "data"), State({"type": "table", "name": ALL}, "id"),
                  State("active-race", "value"), State("tabs", "value"), State("table-params", "data"),
                  prevent_initial_call=True)
    def export(nf, nt, fig_name, fmt, table_name, figs, gids, vdata, tdata, tids, path, tab, table_params):
        trig = callback_context.triggered_id
        stem = f"{Path(path).name if path else 'racelab'}_{tab}"
        if trig == "export-fig-btn" and nf:
            figmap = {g["name"]: f for g, f in zip(gids, figs, strict=True)}
            fig = figmap.get(fig_name)
            if not fig:
                return no_update, f"figure {fig_name!r} is not on this page"
            try:
                data = figure_bytes(fig, fmt)
            except Exception as exc:  # kaleido / Chromium missing: say so, keep the app alive
                return no_update, f"export failed: {type(exc).__name__}: {exc}"
            fname = f"{stem}_{fig_name}.{fmt}"
            return {"content": base64.b64encode(data).decode(), "filename": fname, "base64": True,
                    "type": MIME[fmt]}, f"exported {fname} ({len(data)} bytes)"
        if trig == "export-csv-btn" and nt:
            for tid, vd, d in zip(tids, vdata, tdata, strict=True):
                if tid["name"] == table_name:
                    df = pd.DataFrame(vd if vd is not None else (d or []))
                    fname = f"{stem}_{table_name}.csv"
                    return dcc.send_data_frame(df.to_csv, fname, index=False), f"exported {fname} ({len(df)} rows)"
            if table_name in (table_params or {}) and path:  # a table the page draws but does not list
                df, err = _safe(lambda: store.table(path, table_name, **table_params[table_name]))
                if err:
                    return no_update, err
                fname = f"{stem}_{table_name}.csv"
                return dcc.send_data_frame(df.to_csv, fname, index=False), f"exported {fname} ({len(df)} rows)"
            return no_update, f"table {table_name!r} is not on this page"
        raise PreventUpdate
