"""The Style tab: what draws (the user's shaders or a built-in style, picked in the top bar) and one control
per parameter, live.

The controls come from :func:`~toonshade.studio.params.groups_of`: a style's
own fields in a "General" card, each nested parameter group (``lines``,
``tone``, ``hatching``, ``paper`` of the toon styles) in an expansion of its
own. A value the style refuses is shown on its control and in the error bar,
naming the key; the preview keeps drawing the last good style.
"""
from __future__ import annotations

from typing import Any, Callable

from nicegui import ui

from .params import (Group, Param, angles_to_direction, direction_to_angles, from_hex, groups_of, list_text,
                     to_hex)

OPEN_GROUPS = ("lines",)             # expanded when the tab is built


def css_name(name: str) -> str:
    """``lines.width`` -> ``lines-width`` (for CSS classes the browser tests find)."""
    return name.replace(".", "-").replace("_", "-")


def build(container: ui.element, session, on_mode: Callable[[], None] | None = None) -> None:
    """The tab for what draws now. What draws is picked in one place, the top
    bar's Style picker; this tab names it and holds its parameters."""
    container.clear()
    with container:
        if not session.uses_style:
            ui.label("Drawing with the shaders in the Vertex and Fragment shader tabs (thesis protocol): they set "
                     "their own colours and light. Pick a built-in style in the top bar's Style to draw without "
                     "them and tune its parameters here.").classes("text-sm text-gray-700 ts-mode-note") \
                .mark("mode-note")
            with ui.card().classes("w-full"):
                for p in groups_of(session.scene)[0].params:
                    control(session, "scene", p)
            return
        description = type(session.style_obj).description or session.style_name
        with ui.row().classes("w-full items-center gap-2 no-wrap ts-style-heading"):
            ui.label(f"Drawing with the built-in style '{session.style_name}': {description}. The Vertex and "
                     f"Fragment shader tabs are not used while it draws; the top bar's Style picks another.") \
                .classes("text-sm text-gray-700 ts-mode-note flex-1").mark("mode-note")
            ui.button("Reset", icon="restart_alt", on_click=lambda: reset()).props("flat dense no-caps") \
                .tooltip("back to the preset's own values").mark("style-reset")
        for group in groups_of(session.style_obj):
            _group(session, group)

    def reset() -> None:
        session.set_style(session.style_name)          # the preset afresh
        build(container, session, on_mode)
        if on_mode is not None:
            on_mode()


def _group(session, group: Group) -> None:
    name = group.name or "general"
    with ui.expansion(group.label, caption=group.help or "colour, background, light",
                      value=not group.name or group.name in OPEN_GROUPS) \
            .classes(f"w-full ts-group ts-group-{css_name(name)}") \
            .props("dense header-class=bg-slate-100").mark(f"group-{name}"):
        with ui.column().classes("w-full gap-2 px-2 pb-2"):
            for p in group.params:
                control(session, "style", p)


def _flag(el: ui.element, message: str | None) -> None:
    """Mark a control as refused (Quasar's error state with the message), or clear it."""
    from nicegui.elements.mixins.validation_element import ValidationElement
    if isinstance(el, ValidationElement):
        el.error = message or None
        el.update()
        return
    if message:
        el.props["error"] = True
        el.props["error-message"] = message
    else:
        el.props.pop("error", None)
        el.props.pop("error-message", None)
    el.update()


def control(session, group: str, p: Param) -> None:
    mark = f"param-{group}-{p.name}"
    cls = f"ts-param ts-param-{css_name(p.name)}"
    holder: dict[str, Any] = {"el": None}

    def set_(value) -> bool:
        ok = session.set_param(group, p.name, value)
        el = holder["el"]
        if el is not None and hasattr(el, "without_auto_validation"):
            el.without_auto_validation()          # its error state is ours: the style's answer
        if el is not None and p.kind in ("list", "text", "color"):
            _flag(el, None if ok else session.param_error)
        return ok

    with ui.column().classes(f"w-full gap-0 {cls}"):
        if p.kind in ("float", "int"):
            with ui.row().classes("w-full items-center no-wrap"):
                ui.label(p.label).classes("w-40 text-sm")
                slider = ui.slider(min=p.min, max=p.max, step=p.step, value=p.value,
                                   on_change=lambda e: set_(e.value)).props("label").classes("flex-grow").mark(mark)
                fmt = (lambda v: f"{int(v)}") if p.kind == "int" else (lambda v: f"{v:.3g}")
                ui.label().bind_text_from(slider, "value", backward=fmt).classes("w-12 text-sm")
        elif p.kind == "bool":
            ui.switch(p.label, value=bool(p.value), on_change=lambda e: set_(bool(e.value))).mark(mark)
        elif p.kind == "color":
            _color(p, mark, set_, holder)
        elif p.kind == "direction":
            _direction(p, mark, set_)
        elif p.kind == "vector":
            values = list(p.value)

            def component(i: int, v: float) -> None:
                values[i] = float(v)
                set_(tuple(values))

            with ui.row().classes("w-full items-center no-wrap"):
                ui.label(p.label).classes("w-40 text-sm")
                with ui.column().classes("flex-grow gap-0"):
                    for i, v in enumerate(p.value):
                        ui.slider(min=p.min, max=p.max, step=p.step, value=float(v),
                                  on_change=lambda e, i=i: component(i, e.value)).props("label").mark(f"{mark}-{i}")
        elif p.kind == "choice":
            ui.select(list(p.choices), label=p.label, value=p.value, on_change=lambda e: set_(e.value)) \
                .props("dense outlined").classes("w-64").mark(mark)
        elif p.kind == "list":
            hint = "colours #rrggbb separated by ';' (empty: automatic)" if p.item == "color" else \
                "numbers separated by commas (empty: automatic)"
            holder["el"] = ui.input(p.label, value=list_text(p), placeholder=hint,
                                    on_change=lambda e: set_(e.value)) \
                .props(f'dense outlined hint="{hint}"').classes("w-full").mark(mark)
        elif p.kind == "text":
            holder["el"] = ui.input(p.label, value=p.value, on_change=lambda e: set_(e.value)) \
                .props("dense outlined").classes("w-full").mark(mark)
        elif p.kind == "path":
            ui.input(p.label, value=p.value or "(none)").props(
                'dense outlined readonly hint="a file on the server: set it in a style file (toonshade render '
                '--style my.toml), not from the browser"').classes("w-full").mark(mark)
        if p.help:
            ui.label(p.help).classes("text-xs text-gray-500")


def _color(p: Param, mark: str, set_, holder: dict) -> None:
    fallback = tuple(p.value) if p.value is not None else (0.8, 0.8, 0.8)
    state = {"rgb": fallback}

    def picked(text: str) -> None:
        rgb = from_hex(text)
        if rgb is None or len((text or "").strip().lstrip("#")) not in (3, 6):
            set_(text)                      # reported: not a colour
            return
        state["rgb"] = rgb
        set_(rgb)

    with ui.row().classes("w-full items-center gap-3"):
        picker = ui.color_input(p.label, value=to_hex(fallback), on_change=lambda e: picked(e.value)) \
            .props("dense outlined").classes("w-56").mark(mark)
        holder["el"] = picker
        if p.optional:
            def own(on: bool) -> None:
                picker.set_visibility(not on)
                set_(None if on else state["rgb"])

            ui.switch("the model's own colours", value=p.value is None, on_change=lambda e: own(bool(e.value))) \
                .mark(mark + "-own")
            picker.set_visibility(p.value is not None)


def _direction(p: Param, mark: str, set_) -> None:
    az, el = direction_to_angles(p.value)
    state = {"az": az, "el": el}

    def turn(key: str, value: float) -> None:
        state[key] = float(value)
        set_(angles_to_direction(state["az"], state["el"]))

    ui.label(p.label).classes("text-sm")
    with ui.row().classes("items-center gap-6"):
        with ui.column().classes("items-center gap-0"):
            ui.knob(round(az) % 360, min=0, max=360, step=1, show_value=True, size="72px",
                    on_change=lambda e: turn("az", e.value)).mark(mark + "-azimuth")
            ui.label("azimuth °").classes("text-xs")
        with ui.column().classes("items-center gap-0"):
            ui.slider(min=-90, max=90, step=1, value=round(el),
                      on_change=lambda e: turn("el", e.value)).props("vertical reverse label") \
                .style("height: 72px").mark(mark + "-elevation")
            ui.label("elevation °").classes("text-xs")
