"""Experiments at scale on dask.distributed: sweeps over seeds and settings (sweep,
config, engine), paired statistics (paired), and the named experiments, by registry.

Each experiment is a function (engine, seeds, seconds, outdir) -> (summary, text, figure
path) in one of the modules below; EXPERIMENTS names it, and the CLI takes its choices
from there. Nothing is imported until an experiment runs (the modules load ODE)."""

import os
from importlib import import_module

# name -> (module, function, what it shows); the order is `experiment all`'s
EXPERIMENTS = {
    "gaits": ("paper", "gaits", "the five gaits and standing still, flat ground"),
    "ik": ("paper", "ik", "inverse kinematics against the forward model (Fig. 12)"),
    "feedback-flat": ("paper", "feedback_flat", "force feedback on and off, flat ground"),
    "feedback-rough": (
        "paper",
        "feedback_rough",
        "force feedback on and off, paired over seeds on rough ground",
    ),
    "transition": ("paper", "transition", "the gait transition 6 -> 8 while walking"),
    "steering": ("steering", "steering", "velocity commands reached (ours)"),
    "adaptive": (
        "adaptive",
        "adaptive",
        "heading hold and levelling against the paper's controller (ours)",
    ),
    "slopes": ("slopes", "slopes", "the steepest slope each gait climbs and descends (ours)"),
    "course": ("course", "course", "the outdoor course with each way of choosing the gait"),
    "transport": ("transport", "transport", "the cost of transport per gait and surface"),
}


def run_experiment(name, engine, seeds=20, seconds=10.0, outdir="out/experiments"):
    """Run one experiment on the engine; returns (summary, text, figure path)."""
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}: one of {', '.join(EXPERIMENTS)}")
    module, function, _ = EXPERIMENTS[name]
    os.makedirs(outdir, exist_ok=True)
    run = getattr(import_module(f".{module}", __name__), function)
    return run(engine, seeds=seeds, seconds=seconds, outdir=outdir)
