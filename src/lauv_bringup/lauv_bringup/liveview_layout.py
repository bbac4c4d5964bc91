"""The Foxglove layout of the live view (``docs/foxglove/lauv-layout.json``), built with
foxglove-sdk's ``foxglove.layouts`` from the channel names of :mod:`lauv_bringup.core.liveview`,
so the shipped file names exactly the topics ``lauv_foxglove`` serves (a test compares them).

Regenerate: ``python -m lauv_bringup.liveview_layout > docs/foxglove/lauv-layout.json``
(``--namespace NS`` for a graph under another namespace). docs/liveview.md describes it.
"""
from __future__ import annotations

import argparse
import json
import sys

from lauv_bringup.core import liveview as LV
from lauv_msgs_py.core import topics

#: colours of the three signals in every plot and of the two poses in the 3D panel
SETPOINT_COLOR, TRUTH_COLOR, NAV_COLOR = "#f5a623", "#4a90e2", "#d0021b"


def _fqn(topic: str, ns: str) -> str:
    return topic if topic.startswith("/") else f"/{ns.strip('/')}/{topic}"


def build_layout(ns: str = topics.DEFAULT_NAMESPACE, diagnostics_topic: str = LV.DEFAULTS["diagnostics_topic"]):
    """The layout (a ``foxglove.layouts.Layout``): the 3D panel and the diagnostics on the left,
    the plots on the right (docs/liveview.md)."""
    import foxglove.layouts as fl

    d = LV.derived_topics(ns)

    def plot(title: str, field: str, unit: str, setpoint: str | None = None):
        series = []
        if setpoint:
            series.append(fl.PlotSeries(value=f"{d['view_setpoint']}.{setpoint}", label="setpoint",
                                        color=SETPOINT_COLOR, line_interpolation="step"))
        series += [fl.PlotSeries(value=f"{d['view_truth']}.{field}", label="true", color=TRUTH_COLOR),
                   fl.PlotSeries(value=f"{d['view_nav']}.{field}", label="estimate", color=NAV_COLOR)]
        return fl.PlotPanel(title=title, config=fl.PlotConfig(paths=series, y_axis_label=unit, show_legend=True,
                                                               legend_display="floating", is_synced=True))

    def commands(title: str, fields: list[tuple[str, str]], unit: str):
        return fl.PlotPanel(title=title, config=fl.PlotConfig(
            paths=[fl.PlotSeries(value=f"{d['view_actuators']}.{f}", label=label, line_interpolation="step")
                   for f, label in fields], y_axis_label=unit, show_legend=True, legend_display="floating",
            is_synced=True))

    three_d = fl.ThreeDeePanel(title="vehicle in odom (ENU, z up: the surface is z = 0)", config=fl.ThreeDeeConfig(
        fixed_frame=LV.WORLD_FRAME, follow_tf=LV.DEFAULTS["truth_frame"], follow_mode="follow-position",
        layers={"grid": fl.BaseRendererGridLayerSettings(frame_id=LV.WORLD_FRAME, size=200.0, divisions=20.0)},
        topics={d["track_truth"]: fl.BaseRendererPosesTopicSettings(visible=True, type="line", line_width=0.3,
                                                                     gradient=(TRUTH_COLOR, TRUTH_COLOR)),
                d["track_nav"]: fl.BaseRendererPosesTopicSettings(visible=True, type="line", line_width=0.3,
                                                                   gradient=(NAV_COLOR, NAV_COLOR)),
                _fqn(topics.TRUTH_ODOMETRY, ns): fl.BaseRendererPoseTopicSettings(visible=True, type="arrow",
                                                                                 color=TRUTH_COLOR),
                _fqn(topics.NAV_ODOMETRY, ns): fl.BaseRendererPoseTopicSettings(visible=True, type="arrow",
                                                                               color=NAV_COLOR)}))
    left = [fl.SplitItem(proportion=3, content=three_d)]
    if diagnostics_topic:
        diag = _fqn(diagnostics_topic, ns)
        left.append(fl.SplitItem(proportion=1, content=fl.SplitContainer(direction="row", items=[
            fl.SplitItem(content=fl.DiagnosticsSummaryPanel(
                title="diagnostics", config=fl.DiagnosticsSummaryConfig(topic_to_render=diag, sort_by_level=True))),
            fl.SplitItem(content=fl.DiagnosticsDetailPanel(
                title="diagnostics detail", config=fl.DiagnosticsDetailConfig(topic_to_render=diag)))])))
    right = [plot("heading", "heading_deg", "deg (compass)", "heading_deg"),
             plot("depth", "depth_m", "m (down)", "depth_m"),
             plot("pitch", "pitch_deg", "deg (nose up)", "pitch_deg"),
             commands("fins", [("rudder_deg", "rudder"), ("elevator_deg", "elevator")], "deg"),
             commands("propeller", [("propeller_rpm", "rpm")], "rpm")]
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=fl.SplitContainer(direction="column", items=left)),
        fl.SplitItem(proportion=2, content=fl.SplitContainer(direction="column",
                                                             items=[fl.SplitItem(content=p) for p in right]))]))


def layout_json(ns: str = topics.DEFAULT_NAMESPACE, diagnostics_topic: str = LV.DEFAULTS["diagnostics_topic"]) -> str:
    """The layout as the shipped file holds it: the SDK's JSON, indented, newline at the end."""
    return json.dumps(json.loads(build_layout(ns, diagnostics_topic).to_json()), indent=1) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m lauv_bringup.liveview_layout",
                                description="print the live view's Foxglove layout (JSON)")
    p.add_argument("--namespace", default=topics.DEFAULT_NAMESPACE)
    p.add_argument("--diagnostics-topic", default=LV.DEFAULTS["diagnostics_topic"])
    a = p.parse_args(argv)
    sys.stdout.write(layout_json(a.namespace, a.diagnostics_topic))
    return 0


if __name__ == "__main__":
    sys.exit(main())
