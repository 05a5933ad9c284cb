"""What every experiment shares: running a list of walks on the engine, and refusing to
summarise when some of them failed."""


class RunsFailed(RuntimeError):
    """Some runs of an experiment failed: it cannot be summarised honestly without them."""


def run_walks(engine, configs, label="walks"):
    """Metrics of each config (hexapod.experiments.config), in order; RunsFailed if any
    run failed."""
    ran = engine.run(configs, label=label)
    failed = [(c, e) for c, _, e in ran if e is not None]
    if failed:
        raise RunsFailed(
            f"{len(failed)} of {len(ran)} runs failed, first {failed[0][0]}: {failed[0][1]}"
        )
    return [m for _, m, _ in ran]


def require_all(res):
    """A sweep's result (hexapod.experiments.sweep.run_sweep), or RunsFailed if any of its
    runs failed."""
    if res["failed"]:
        raise RunsFailed(f"{len(res['failed'])} runs failed, first {res['failed'][0]}")
    return res
