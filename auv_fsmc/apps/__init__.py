"""Applications that compose the nodes, recording and reports: mission_runner, the in-memory run recorder."""
