"""Colours and line styles shared by the keepout.plot figures: the sheet's panels and the animation."""

from __future__ import annotations

from matplotlib.colors import to_rgb

# Components x, y, z (and the body axes x_b, y_b, z_b) by colour.
COMPONENT_COLOURS = ("tab:red", "tab:green", "tab:blue")
# Runs by line style (and, where one quantity is drawn per run, by colour).
RUN_STYLES = ("-", "--", ":", "-.")
RUN_COLOURS = ("black", "tab:purple", "tab:brown", "tab:cyan", "tab:olive", "tab:pink")
CONE_COLOURS = ("tab:orange", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")
# Reaction wheels 1..8 (the most a scenario can have) by colour, in the wheel panels.
WHEEL_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray")
BORESIGHT_COLOUR = "black"
# Sensors by colour on the spheres: the first sensor's boresight is BORESIGHT_COLOUR, as with one sensor.
SENSOR_COLOURS = (BORESIGHT_COLOUR, "darkcyan", "darkmagenta", "darkgoldenrod", "navy", "maroon")
# Keep-in zones ("stay inside"): a translucent light fill and a dashed rim, unlike the opaque keep-out caps.
KEEP_IN_ALPHA = 0.3
KEEP_IN_RIM = (0, (5, 3))


def run_style(i: int) -> str:
    return RUN_STYLES[i % len(RUN_STYLES)]


def run_colour(i: int) -> str:
    return RUN_COLOURS[i % len(RUN_COLOURS)]


def cone_colour(i: int) -> str:
    return CONE_COLOURS[i % len(CONE_COLOURS)]


def sensor_colour(i: int) -> str:
    return SENSOR_COLOURS[i % len(SENSOR_COLOURS)]


def wheel_colour(i: int) -> str:
    return WHEEL_COLOURS[i % len(WHEEL_COLOURS)]


def tint(colour, white: float):
    """colour mixed with white (0: the colour, 1: white), opaque: the caps are drawn opaque so
    that their facets do not show seams."""
    r, g, b = to_rgb(colour)
    return (r + (1 - r) * white, g + (1 - g) * white, b + (1 - b) * white)
