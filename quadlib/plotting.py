# Drawing and animating the vehicle with matplotlib (imported lazily: quadlib itself needs only numpy).
"""3-D drawing of the quadcopter's body axes and rotors, and an animation of a simulated flight."""

import numpy as np

from .kinematics import rotation_matrix
from .params import PAPER_PARAMS, vehicle_of, rotor_layout

__all__ = ["draw_vehicle", "animate_flight", "animation_html", "arm_length", "SPIN_COLOURS"]

#: Colours of the rotors by spin sign: clockwise seen from above (+1) and anticlockwise (-1).
SPIN_COLOURS = {1.0: "tab:orange", -1.0: "tab:purple"}


def _rotor_circle(centre, B, radius, axis=(0.0, 0.0, 1.0), n=24):
    """A circle of ``radius`` about ``centre`` in the plane normal to the body vector ``axis``."""
    axis = np.asarray(axis, dtype=float)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    a = np.linspace(0, 2 * np.pi, n)
    ring = radius * (np.outer(e1, np.cos(a)) + np.outer(e2, np.sin(a)))
    return centre[:, None] + B @ ring


def arm_length(params):
    """The largest distance of a rotor hub from the centre of mass [m]: the drawing's length scale."""
    return float(np.linalg.norm(vehicle_of(params).positions, axis=1).max())


def draw_vehicle(ax, x, params=PAPER_PARAMS, scale=1.0):
    """Draw arms, rotor discs and body axes of the vehicle in state ``x`` on a 3-D axes.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    x : array_like, shape (12,)
        State; the angles (entries 3-5) and position (entries 6-8, [m]) are used.
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        The rotor layout: positions, axes and spins (any number of rotors).
    scale : float, optional
        Magnification of the vehicle relative to the scene (1 = true size).

    Returns
    -------
    artists : list
        The matplotlib artists drawn, so an animation can remove them.
    """
    params = vehicle_of(params)
    x = np.asarray(x, dtype=float)
    B = rotation_matrix(*x[3:6])
    r = x[6:9]
    layout = rotor_layout(params)
    L = arm_length(params)
    # rotor discs: 0.35 of the arm, but small enough not to overlap their neighbours
    gaps = np.linalg.norm(layout.positions[:, None] - layout.positions[None], axis=-1)
    gaps[gaps == 0] = np.inf
    radius = min(0.35 * L, 0.45 * gaps.min()) if len(layout.spins) > 1 else 0.35 * L
    artists = []
    for k, (p_i, a_i, s_i) in enumerate(zip(layout.positions, layout.axes, layout.spins)):
        tip = r + scale * B @ p_i
        artists += ax.plot(*np.stack([r, tip]).T, color="0.25", lw=2)
        ring = _rotor_circle(tip, B, scale * radius, a_i)
        artists += ax.plot(*ring, color=SPIN_COLOURS[float(s_i)], lw=1.5)
        artists.append(ax.text(*(tip + 0.15 * scale * L * B @ a_i), str(k + 1), fontsize=8))
    for k, colour in enumerate(["tab:red", "tab:green", "tab:blue"]):
        end = r + 1.6 * scale * L * B[:, k]
        artists += ax.plot(*np.stack([r, end]).T, color=colour, lw=1.2)
    return artists


def animate_flight(t, x, params=PAPER_PARAMS, *, frames=60, scale=3.0, interval=80):
    """An animation of a trajectory: the vehicle, its path so far and the time.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times [s].
    x : array_like, shape (N, 12)
        States at those times.
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        The vehicle drawn (any rotor layout).
    frames : int, optional
        Number of frames, spread evenly in time.
    scale : float, optional
        Magnification of the vehicle, so that it is visible on the scale of the path.
    interval : int, optional
        Delay between frames [ms].

    Returns
    -------
    matplotlib.animation.FuncAnimation
        Call ``.to_jshtml()`` for a self-contained HTML player.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    params = vehicle_of(params)
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    times = np.linspace(t[0], t[-1], frames)
    states = np.array([np.interp(times, t, x[:, k]) for k in range(12)]).T
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    pad = 1.6 * scale * arm_length(params)
    lo, hi = x[:, 6:9].min(axis=0) - pad, x[:, 6:9].max(axis=0) + pad
    span = (hi - lo).max()
    mid = (hi + lo) / 2
    ax.set(xlim=(mid[0] - span / 2, mid[0] + span / 2), ylim=(mid[1] - span / 2, mid[1] + span / 2),
           zlim=(max(0.0, mid[2] - span / 2), mid[2] + span / 2),
           xlabel="$r_1$ [m]", ylabel="$r_2$ [m]", zlabel="$r_3$ [m]")
    path, = ax.plot([], [], [], color="0.6", lw=1)
    label = ax.text2D(0.02, 0.95, "", transform=ax.transAxes)
    drawn = []

    def update(i):
        for a in drawn:
            a.remove()
        drawn.clear()
        path.set_data_3d(*states[: i + 1, 6:9].T)
        drawn.extend(draw_vehicle(ax, states[i], params, scale))
        label.set_text(f"t = {times[i]:.2f} s")
        return [path, label, *drawn]

    anim = FuncAnimation(fig, update, frames=frames, interval=interval, blit=False)
    plt.close(fig)
    return anim


def animation_html(anim):
    """Self-contained HTML for an animation, with no request to the network.

    matplotlib's ``to_jshtml`` links the Font Awesome 4 stylesheet from a CDN for its player
    buttons; the link is dropped here (pages that already carry Font Awesome, as the book's
    theme does, still show the icons).

    Parameters
    ----------
    anim : matplotlib.animation.Animation

    Returns
    -------
    str
        HTML with the frames embedded as base64 images.
    """
    import re

    return re.sub(r"<link[^>]+font-awesome[^>]*>", "", anim.to_jshtml())
