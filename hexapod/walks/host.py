"""The host driver: the controller in this process drives the simulated robot directly."""

from ..loop import control_loop


def run_on_host(
    controller,
    robot,
    steps,
    schedule,
    commands,
    blend,
    progress=False,
    label="walk",
    pose_fix_every=0,
    guard=None,
    ground_gait=None,
    linger=None,
):
    """control_loop on `robot` (a SimRobot), handing over from the pose it stands in over
    `blend` steps, with the power guard `guard` and the oracle `ground_gait` if any,
    stopping `linger` steps after a route's end if given; returns the log."""
    return control_loop(
        controller,
        robot,
        steps,
        schedule,
        progress=progress,
        label=label,
        blend=blend,
        start=robot.offset.copy(),
        commands=commands,
        pose_fix_every=pose_fix_every,
        guard=guard,
        ground_gait=ground_gait,
        linger=linger,
    )
