"""The live console (ours; docs/logs.md, "The console"): a walk stepped live (session)
and the browser's view of it (server, on viser: the `console` extra)."""
