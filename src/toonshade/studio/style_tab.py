"""The Style tab: one control per parameter (see ``params.py``), live."""
from __future__ import annotations

from nicegui import ui

from .params import Param, angles_to_direction, direction_to_angles, from_hex, params_of, to_hex


def build(container: ui.element, session) -> None:
    from .app import EDITOR, style_names
    container.clear()
    options = {EDITOR: "the shaders in the editor tabs"} | {n: f"built-in style: {n}" for n in style_names()}

    def pick(name: str) -> None:
        session.set_style(name)
        build(container, session)

    with container:
        ui.select(options, label="Draw with", value=session.style_name if session.style_name in options else EDITOR,
                  on_change=lambda e: pick(e.value)).classes("w-80").mark("style-picker")
        if session.style_obj is None:
            ui.label("The editors' shaders set their own colours and light (thesis protocol); "
                     "pick a built-in style to tune its parameters here.").classes("text-sm text-gray-600")
            for p in params_of(session.scene):
                control(session, "scene", p)
            return
        ui.label(type(session.style_obj).description or session.style_name).classes("text-sm text-gray-600")
        for p in params_of(session.style_obj):
            control(session, "style", p)


def control(session, group: str, p: Param) -> None:
    def set_(value) -> None:
        session.set_param(group, p.name, value)

    mark = f"param-{group}-{p.name}"
    with ui.column().classes("w-full gap-0"):
        if p.kind in ("float", "int"):
            with ui.row().classes("w-full items-center no-wrap"):
                ui.label(p.label).classes("w-40 text-sm")
                slider = ui.slider(min=p.min, max=p.max, step=p.step, value=p.value,
                                   on_change=lambda e: set_(e.value)).props("label").classes("flex-grow").mark(mark)
                ui.label().bind_text_from(slider, "value", backward=lambda v: f"{v:.3g}").classes("w-12 text-sm")
        elif p.kind == "bool":
            ui.switch(p.label, value=bool(p.value), on_change=lambda e: set_(bool(e.value))).mark(mark)
        elif p.kind == "color":
            ui.color_input(p.label, value=to_hex(p.value),
                           on_change=lambda e: (rgb := from_hex(e.value)) and set_(rgb + tuple(p.value[3:]))) \
                .classes("w-64").mark(mark)
        elif p.kind == "direction":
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
            ui.select(list(p.choices), label=p.label, value=p.value, on_change=lambda e: set_(e.value)).mark(mark)
        elif p.kind == "text":
            ui.input(p.label, value=p.value, on_change=lambda e: set_(e.value)).mark(mark)
        if p.help:
            ui.label(p.help).classes("text-xs text-gray-500")
