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
    from ..video import check_video_path, load_log, render_with_bar

    out = args.video or os.path.join(
        args.log if os.path.isdir(args.log) else os.path.dirname(args.log) or ".", "walk.mp4"
    )
    try:
        check_video_path(out)  # before any work: a rendering takes minutes
    except ValueError as e:
        raise UsageError(("--video " if args.video else "the video ") + str(e)) from None
    try:
        log, params, terrain, meta = load_log(args.log)
    except (OSError, ValueError) as e:  # each names the file
        raise UsageError(str(e)) from None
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
    print(f"video: {render_with_bar(log, params, terrain, out, title)}")
    return 0
