"""`hexapod replay`: a walk's video, rendered from its saved log."""

import os

from ._args import UsageError, add_command


def add_parser(sub):
    rp = add_command(sub, "replay", "a walk's video, rendered from its saved log", cmd_replay)
    rp.add_argument("log", help="a walk's --out directory, or its log.npz")
    rp.add_argument(
        "--video",
        metavar="FILE",
        help="the video to write (default: walk.mp4 beside the log; a .gif needs no ffmpeg)",
    )


def cmd_replay(args):
    from ..report import walk_title
    from ..video import load_log, render_with_bar

    try:
        log, params, terrain, meta = load_log(args.log)
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise UsageError(f"{args.log}: {e}") from None
    walk = meta.get("walk", {})
    title = (
        walk_title(
            walk.get("period", int(log["period"][0])),
            terrain,
            walk.get("switch_to"),
            walk.get("switch_at"),
            walk.get("command"),
            walk.get("course", walk.get("commands")),
        )
        + " (replay)"
    )
    out = args.video or os.path.join(
        args.log if os.path.isdir(args.log) else os.path.dirname(args.log) or ".", "walk.mp4"
    )
    print(f"video: {render_with_bar(log, params, terrain, out, title)}")
    return 0
